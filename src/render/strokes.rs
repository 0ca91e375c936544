//! Dashed lines and arrows in pixels (plotters has neither).

use super::text::Area;
use plotters::prelude::*;
use pushgrasp_core::math::Real;

/// A dashed polyline in pixels: dashes `dash` long, `gap` apart, continuing across vertices.
pub(super) fn dashed<DB: DrawingBackend>(
    root: &Area<DB>,
    pts: &[(i32, i32)],
    style: ShapeStyle,
    dash: i32,
    gap: i32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (dash, gap) = (Real::from(dash.max(1)), Real::from(gap.max(1)));
    let f = |p: (i32, i32)| (Real::from(p.0), Real::from(p.1));
    let px = |p: (Real, Real)| (p.0.round() as i32, p.1.round() as i32);
    let (mut on, mut left) = (true, dash);
    let mut current: Vec<(i32, i32)> = pts.first().map(|&p| vec![p]).unwrap_or_default();
    for w in pts.windows(2) {
        let (mut a, b) = (f(w[0]), f(w[1]));
        let mut len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while len > 0.0 {
            let s = left.min(len);
            let p = (a.0 + (b.0 - a.0) * s / len, a.1 + (b.1 - a.1) * s / len);
            if on {
                current.push(px(p));
            }
            (a, len, left) = (p, len - s, left - s);
            if left <= 0.0 {
                if on && current.len() > 1 {
                    root.draw(&PathElement::new(std::mem::take(&mut current), style))?;
                }
                current.clear();
                on = !on;
                left = if on { dash } else { gap };
                if on {
                    current.push(px(a));
                }
            }
        }
    }
    if on && current.len() > 1 {
        root.draw(&PathElement::new(current, style))?;
    }
    Ok(())
}

/// A line from `p` to `q` with an arrowhead at `q`.
pub(super) fn arrow<DB: DrawingBackend>(
    root: &Area<DB>,
    p: (i32, i32),
    q: (i32, i32),
    style: ShapeStyle,
    head: Real,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.draw(&PathElement::new(vec![p, q], style))?;
    let (dx, dy) = (Real::from(q.0 - p.0), Real::from(q.1 - p.1));
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let head = head.min(0.6 * len).max(4.0);
    let (ux, uy) = (dx / len, dy / len);
    let wing = |side: Real| {
        let (c, s) = (0.5f64.cos(), side * 0.5f64.sin());
        let (rx, ry) = (ux * c - uy * s, ux * s + uy * c);
        ((Real::from(q.0) - rx * head).round() as i32, (Real::from(q.1) - ry * head).round() as i32)
    };
    root.draw(&Polygon::new(vec![q, wing(1.0), wing(-1.0)], style.color.filled()))?;
    Ok(())
}
