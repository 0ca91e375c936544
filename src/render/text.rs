//! Text in pictures: the embedded font, its metrics, and text that bitmaps set correctly.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use pushgrasp_core::math::Real;
use std::sync::Once;

/// The font family every text uses (the embedded DejaVu Sans, no system fonts needed).
pub(crate) const FONT: &str = "sans-serif";

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font; a failure would only lose the text.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, include_bytes!("../../assets/DejaVuSans.ttf"));
    });
}

pub(super) type Area<DB> = DrawingArea<DB, Shift>;

/// DejaVu Sans advance widths and left bearings (glyph xMin), in font units, for ' '..='~'.
///
/// plotters' ab_glyph text drops every glyph's left bearing (so "17" reads "1 7" and
/// "objects" reads "ob jects"); bitmap text is therefore set glyph by glyph from these.
const GLYPHS: [(u16, i16); 95] = [
    (651, 0),
    (821, 309),
    (942, 197),
    (1716, 158),
    (1303, 170),
    (1946, 113),
    (1597, 129),
    (563, 197),
    (799, 176),
    (799, 164),
    (1024, 61),
    (1716, 217),
    (651, 158),
    (739, 100),
    (651, 219),
    (690, 0),
    (1303, 135),
    (1303, 225),
    (1303, 150),
    (1303, 156),
    (1303, 100),
    (1303, 158),
    (1303, 143),
    (1303, 168),
    (1303, 139),
    (1303, 129),
    (690, 240),
    (690, 158),
    (1716, 217),
    (1716, 217),
    (1716, 217),
    (1087, 147),
    (2048, 135),
    (1401, 16),
    (1405, 201),
    (1430, 115),
    (1577, 201),
    (1294, 201),
    (1178, 201),
    (1587, 115),
    (1540, 201),
    (604, 201),
    (604, -106),
    (1343, 201),
    (1141, 201),
    (1767, 201),
    (1532, 201),
    (1612, 115),
    (1235, 201),
    (1612, 115),
    (1423, 201),
    (1300, 135),
    (1251, -6),
    (1499, 178),
    (1401, 16),
    (2025, 68),
    (1403, 61),
    (1251, -4),
    (1403, 92),
    (799, 176),
    (690, 0),
    (799, 199),
    (1716, 217),
    (1024, -20),
    (1024, 170),
    (1255, 123),
    (1300, 186),
    (1126, 113),
    (1300, 113),
    (1260, 113),
    (721, 47),
    (1300, 113),
    (1298, 186),
    (569, 193),
    (569, -37),
    (1186, 186),
    (569, 193),
    (1995, 186),
    (1298, 186),
    (1253, 113),
    (1300, 186),
    (1300, 113),
    (842, 186),
    (1067, 111),
    (803, 55),
    (1298, 174),
    (1212, 61),
    (1675, 86),
    (1212, 59),
    (1212, 61),
    (1075, 88),
    (1303, 256),
    (690, 260),
    (1303, 256),
    (1716, 217),
];
/// ab_glyph's pixel scale is per ascender - descender (1901 + 483 units), not per em.
const FONT_HEIGHT: Real = 2384.0;

/// Advance and left bearing of `ch` in font units, if it is printable ASCII.
fn metrics(ch: char) -> Option<(u16, i16)> {
    (ch as usize).checked_sub(32).and_then(|i| GLYPHS.get(i)).copied()
}

/// The width in pixels of `words` set at `size` (non-ASCII characters count as wide ones).
pub(super) fn text_width(words: &str, size: u32) -> Real {
    let k = Real::from(size) / FONT_HEIGHT;
    words.chars().map(|ch| Real::from(metrics(ch).map_or(1400, |m| m.0)) * k).sum()
}

/// `words` broken at spaces into lines at most `width` pixels wide at `size` (a word
/// longer than that gets a line of its own).
pub(super) fn wrap(words: &str, size: u32, width: Real) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in words.split(' ').filter(|w| !w.is_empty()) {
        let candidate = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
        if !line.is_empty() && text_width(&candidate, size) > width {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// Text of `size` pixels, anchored at its top left.
fn style(size: u32, color: &RGBColor) -> TextStyle<'_> {
    TextStyle::from((FONT, size).into_font()).color(color).pos(Pos::new(HPos::Left, VPos::Top))
}

/// Text at `pos` (top left): whole strings in SVG, glyph by glyph in bitmaps (see [`GLYPHS`]).
pub(super) fn label<DB: DrawingBackend>(
    root: &Area<DB>,
    raster: bool,
    words: &str,
    pos: (i32, i32),
    size: u32,
    color: &RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = style(size, color);
    if !raster {
        return root.draw(&Text::new(words, pos, style));
    }
    let k = Real::from(size) / FONT_HEIGHT;
    let mut pen = Real::from(pos.0);
    let mut buf = [0u8; 4];
    for ch in words.chars() {
        let (advance, bearing) = match metrics(ch) {
            Some((a, b)) => (Real::from(a) * k, (Real::from(b) * k).floor()),
            None => {
                let c: &str = ch.encode_utf8(&mut buf);
                (Real::from(root.estimate_text_size(c, &style)?.0), 0.0)
            }
        };
        if !ch.is_whitespace() {
            let c: &str = ch.encode_utf8(&mut buf);
            root.draw(&Text::new(c, ((pen + bearing).round() as i32, pos.1), style.clone()))?;
        }
        pen += advance;
    }
    Ok(())
}

/// [`label`] on a white box (for text over a busy picture).
pub(super) fn boxed_label<DB: DrawingBackend>(
    root: &Area<DB>,
    raster: bool,
    words: &str,
    pos: (i32, i32),
    size: u32,
    color: &RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let w = text_width(words, size).ceil() as i32;
    let h = (Real::from(size) * 1.15).ceil() as i32;
    root.draw(&Rectangle::new([(pos.0 - 2, pos.1 - 1), (pos.0 + w + 2, pos.1 + h)], WHITE.mix(0.82).filled()))?;
    label(root, raster, words, pos, size, color)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_add_up_and_lines_wrap_at_the_width() {
        // "1" advances 1303 font units; at size FONT_HEIGHT a unit is a pixel.
        assert!((text_width("11", 2384) - 2606.0).abs() < 1e-9);
        assert_eq!(text_width("", 12), 0.0);
        let lines = wrap("one two three four five six", 12, text_width("one two three", 12));
        assert_eq!(lines, ["one two three", "four five six"]);
        assert_eq!(wrap("unbreakablewordlongerthanthewidth", 12, 10.0).len(), 1);
        assert_eq!(wrap("", 12, 100.0), [""]);
        for line in wrap("the quick brown fox jumps over the lazy dog again and again", 13, 120.0) {
            assert!(text_width(&line, 13) <= 120.0 || !line.contains(' '), "{line}");
        }
    }
}
