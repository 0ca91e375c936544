//! An arm's site on the table and the paper's experiment laid out on it (§7, issue 21).
//!
//! The site is the largest annular sector about the arm's first joint axis in which, in the
//! arm's own maps, every point is reachable at `grasp_z` and in `push_z`'s resolved set
//! (probed on rays every 0.5 degrees, every 5 mm along them), less margins: 8 cm inside,
//! 3 cm outside (the planner keeps pushed objects 2 cm from the reach's edge) and 3 cm
//! from the sector's sides. Nothing in it is a number of one arm: the joint-1 limit or the
//! seam where the resolved set meets itself (a joint vector cannot be continuous all the
//! way round) bounds the angle, the reach the radii.
//!
//! A layout for T regions (`SiteLayout`) splits the sector at a radius: the work area is
//! the inner band, the T regions lie in the outer band, so that pushes carry objects away
//! from the base, as in the paper's experiments. The regions are spread evenly in angle
//! ([`ArmRegions::Spread`], T = 2 on either side of the base) or stand side by side about
//! the sector's middle ([`ArmRegions::SideBySide`], as on the paper's table), each a convex
//! polygon: a chord at the split radius on the base's side and an outer arc
//! (a vertex every 10 degrees or less), at most [`MAX_SPREAD`] wide; the work area keeps
//! 3 cm from every region. The split radius and the regions' spread are those at which the
//! objects asked for fit best (their area with the generator's 5 mm clearance at
//! [`WORK_LOAD`] of the work area, each region's share at a [`REGION_LOADS`] of it).
//!
//! Three more choices make the layout the paper's where the objects leave room for them
//! (the generator tries them in order and keeps the first at which the objects fit and
//! can be placed): the regions' outer arc stops [`APRON`] short of the sector's, room for
//! a push's overshoot in execution (last without the apron); the regions are as roomy as
//! the first of [`REGION_LOADS`] at which the objects fit; and the work area lies only in
//! front of the regions, at their angles, widened by [`WIDEN`]'s steps as far as the
//! objects need. This departs from the layouts of earlier versions (work area round
//! the whole sector, regions to its edge), so `gen --arm` scenes changed.
//!
//! Spread is the default: it leaves the work area the most room in front of the regions.
//! Side by side, an object in front of the wrong region has its own beside it, not across
//! the base's unreachable disc, so that labelled (C = N) sorting can push more of them home (docs/results/large3d.md,
//! session 24).

use crate::arm::motion::home_joints;
use crate::arm::{Arm, ArmReach, Heights, MapOptions};
use crate::math::{Point, Real, Vector};
use crate::polygon::ConvexPolygon;
use std::f64::consts::{PI, TAU};

/// Most of the work area the objects may cover, each counted with the generator's
/// clearance around it (random placement jams at about 0.52 of it for squares at random
/// angles).
pub const WORK_LOAD: Real = 0.45;
/// Most of a region's area its share of the objects may cover, tried in this order: the
/// first as roomy as the tabletop generator's regions (`gen` without `--arm`), the last
/// the most the arm's reach can spare. Roomier regions take fewer actions to fill by
/// pushing: in regions 9.5 cm deep at 0.55 (TX90, 2 cm cubes, N = 200), piles pushed in ran
/// out of the far edge and came back one grasp at a time (docs/results/large3d.md).
pub const REGION_LOADS: [Real; 2] = [0.35, 0.55];
/// The widest angle a region spans (a wider chord would cut deep into the work area).
pub const MAX_SPREAD: Real = 2.0 * PI / 3.0;
/// How far (degrees) the work area may reach beyond the regions' angles, tried in this
/// order until the objects fit: first only in front of the regions, the last step the
/// whole sector (a region spans at most 120 degrees, so 360 beyond it covers any sector).
pub const WIDEN: [Real; 7] = [0.0, 10.0, 20.0, 40.0, 60.0, 90.0, 360.0];
/// Room left for a push's overshoot between the regions' outer arc and the site's outer
/// radius (m), where the objects fit with it: in the 3D world a pile pushed 0.2-1 m runs
/// 0.1-0.3 m beyond its 2D prediction (docs/results/large3d.md), and with regions against
/// the reach's edge the closed loop's reach margin forbids most pushes into them.
pub const APRON: Real = 0.15;
/// Clearance between the work area and the regions, and between regions.
pub const SITE_GAP: Real = 0.03;

/// Where on the site the T regions stand.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ArmRegions {
    /// Evenly spread in angle round the sector (T = 2: on either side of the base), each
    /// up to 120 degrees wide (`MAX_SPREAD`): the most room, but an object may start across the base
    /// from its region, where no push carries it.
    #[default]
    Spread,
    /// Side by side about the sector's middle, each up to 120 degrees wide, as the
    /// paper's table puts its regions next to each other beyond one work area (`gen`
    /// without `--arm`): an object in front of the wrong region has its own beside it or
    /// further along the same side, not across the base; the work area has less room.
    SideBySide,
}

const RAYS: usize = 720;
const RAY_STEP: Real = 0.005;
/// Objects start this far outside the reach's inner edge: long pushes across the work area
/// drag objects sideways in 3D, and with 2 cm the first 3D closed loops at N = 200 (TX90
/// and UR10) and the quick start's lost an object inside the inner edge within 1-4 pushes;
/// with 8 cm the TX90's N = 200 loop and the quick start's sort, nothing lost.
const MARGIN_IN: Real = 0.08;
const MARGIN_OUT: Real = 0.03;
const MARGIN_SIDE: Real = 0.03;
/// Spacing of the cells the work area's size is counted on.
const AREA_CELL: Real = 0.01;

/// The usable annular sector of an arm's maps: the largest annular sector about the arm's
/// first joint axis reachable at `grasp_z` and in `push_z`'s resolved set, less margins (8 cm
/// inside, 3 cm outside and from the sector's sides).
#[derive(Clone, Debug)]
pub struct ArmSite {
    /// The arm with its maps, resolved from `home` as a scene at `home` builds them.
    pub reach: ArmReach,
    /// Where the tool starts, at transit_z (the sector's middle).
    pub home: Point,
    /// The first joint's axis on the table: the sector's centre.
    pub centre: Point,
    /// The sector's radii, inner and outer.
    pub radii: [Real; 2],
    /// The sector's angles, `angles[0] < angles[1] <= angles[0] + 2 pi`.
    pub angles: [Real; 2],
}

/// Why an arm has no site.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct NoSite(pub String);

/// Whether the maps let the arm grasp and push at `x`.
fn usable(reach: &ArmReach, x: &Point) -> bool {
    reach.grasp.reach(x) && reach.push.resolved(x)
}

/// The largest annular sector of usable points about `c` (radii and angles, before margins).
fn largest_sector(reach: &ArmReach, c: Point, rmax: Real) -> Option<([Real; 2], [Real; 2])> {
    let steps = (rmax / RAY_STEP).ceil() as usize;
    // Per ray, its longest run of usable radii.
    let runs: Vec<Option<(Real, Real)>> = (0..RAYS)
        .map(|k| {
            let a = TAU * k as Real / RAYS as Real;
            let u = Vector::new(a.cos(), a.sin());
            let (mut best, mut start): (Option<(usize, usize)>, Option<usize>) = (None, None);
            for i in 1..=steps + 1 {
                let ok = i <= steps && usable(reach, &(c + u * (i as Real * RAY_STEP)));
                match (ok, start) {
                    (true, None) => start = Some(i),
                    (false, Some(s)) => {
                        if best.is_none_or(|(b0, b1)| b1 - b0 < i - 1 - s) {
                            best = Some((s, i - 1));
                        }
                        start = None;
                    }
                    _ => {}
                }
            }
            best.map(|(a, b)| (a as Real * RAY_STEP, b as Real * RAY_STEP))
        })
        .collect();
    let mut best: Option<(Real, [Real; 2], [usize; 2])> = None;
    for k0 in 0..RAYS {
        let (mut lo, mut hi) = (0.0, Real::INFINITY);
        for len in 1..=RAYS {
            let Some((a, b)) = runs[(k0 + len - 1) % RAYS] else { break };
            lo = Real::max(lo, a);
            hi = Real::min(hi, b);
            if hi <= lo {
                break;
            }
            let area = len as Real * (hi * hi - lo * lo);
            if best.as_ref().is_none_or(|b| b.0 < area) {
                best = Some((area, [lo, hi], [k0, len]));
            }
        }
    }
    let (_, r, [k0, len]) = best?;
    let step = TAU / RAYS as Real;
    Some((r, [k0 as Real * step, (k0 + len - 1) as Real * step]))
}

impl ArmSite {
    /// The site of `arm` at `heights`: maps built from a start in front of the arm, the
    /// sector found in them, home put at its middle at transit_z, the maps built again from
    /// home (as the scene will) and the sector found again in those.
    pub fn new(arm: &Arm, heights: Heights) -> Result<ArmSite, NoSite> {
        let opts = MapOptions::default();
        let s = arm.shoulder();
        let centre = Point::new(s.x, s.y);
        let rmax = arm.chain.extent() + arm.tool.abs();
        let start = centre + Vector::new(0.0, 0.55 * rmax);
        let first = ArmReach::new(arm.clone(), heights, start, &opts);
        let none = || NoSite("no annular sector of the arm's maps is reachable at grasp_z and pushable".into());
        let (r, a) = largest_sector(&first, centre, rmax).ok_or_else(none)?;
        let (mid_r, mid_a) = ((r[0] + r[1]) / 2.0, (a[0] + a[1]) / 2.0);
        let round = |v: Real| (v * 1e6).round() / 1e6;
        let home = Point::new(round(centre.x + mid_r * mid_a.cos()), round(centre.y + mid_r * mid_a.sin()));
        let reach = ArmReach::new(arm.clone(), heights, home, &opts);
        let (r, a) = largest_sector(&reach, centre, rmax).ok_or_else(none)?;
        if home_joints(&reach, &home).is_err() {
            return Err(NoSite(format!("the arm cannot hold its tool at home ({}, {}) at transit_z", home.x, home.y)));
        }
        let radii = [r[0] + MARGIN_IN, r[1] - MARGIN_OUT];
        let side = MARGIN_SIDE / radii[0].max(1e-3);
        let angles = [a[0] + side, a[1] - side];
        if radii[1] - radii[0] < 0.1 || angles[1] <= angles[0] {
            return Err(NoSite(format!(
                "the arm's usable sector (radii {:.3} to {:.3} m, {:.0} degrees) is too small for a layout",
                r[0],
                r[1],
                (a[1] - a[0]).to_degrees()
            )));
        }
        Ok(ArmSite { reach, home, centre, radii, angles })
    }

    /// Whether `x` is in the sector.
    pub fn contains(&self, x: &Point) -> bool {
        let d = x - self.centre;
        let r = d.norm();
        let off = (d.y.atan2(d.x) - self.angles[0]).rem_euclid(TAU);
        r >= self.radii[0] && r <= self.radii[1] && off <= self.angles[1] - self.angles[0]
    }

    /// The layouts for `t` regions, in the order the generator tries them (module doc): for
    /// the apron `APRON` (15 cm), then none; in each, regions at each of `REGION_LOADS`; in
    /// each, the work area each of `WIDEN` beyond the regions' angles. Each is the one that fits best objects of total area `effective` (each
    /// counted with the generator's clearance) and regions' shares `shares` (the area each
    /// must hold), with how well it fits: the least of the work area's and each region's
    /// room over what it must hold (at least 1 when the objects fit). Made one at a time,
    /// as the caller asks for them; the last is the old layout (whole sector, no apron).
    pub fn layouts<'a>(
        &'a self,
        t: usize,
        effective: Real,
        shares: &'a [Real],
        place: ArmRegions,
    ) -> impl Iterator<Item = (SiteLayout, Real)> + 'a {
        [APRON, 0.0]
            .into_iter()
            .flat_map(|apron| REGION_LOADS.into_iter().map(move |load| (apron, load)))
            .flat_map(|(apron, load)| WIDEN.into_iter().map(move |widen| (widen.to_radians(), apron, load)))
            .map(move |(widen, apron, load)| self.layout(t, effective, shares, place, [widen, apron, load]))
    }

    /// The split radius and spread that fit best with the work area `widen` (radians)
    /// beyond each region's angles and the regions' outer arc `apron` inside the site's,
    /// with the fit counted on the cells the objects are placed by.
    fn layout(
        &self,
        t: usize,
        effective: Real,
        shares: &[Real],
        place: ArmRegions,
        [widen, apron, load]: [Real; 3],
    ) -> (SiteLayout, Real) {
        let [ra, rb] = [self.radii[0], self.radii[1] - apron];
        let fit_of = |l: &SiteLayout, cell: Real| {
            let mut fit = WORK_LOAD * l.work_area(0.0, cell) / effective.max(1e-12);
            for (p, share) in l.regions.iter().zip(shares) {
                fit = fit.min(load * p.area() / share.max(1e-12));
            }
            fit
        };
        let mut best: Option<(SiteLayout, Real)> = None;
        let mut r_in = ra + 0.1;
        while r_in <= rb - 0.08 {
            for spread in [MAX_SPREAD / 2.0, MAX_SPREAD * 0.625, MAX_SPREAD * 0.75, MAX_SPREAD * 0.875, MAX_SPREAD] {
                let Some(l) = self.split(t, place, r_in, spread, widen, rb) else { continue };
                let fit = fit_of(&l, 4.0 * AREA_CELL);
                if best.as_ref().is_none_or(|b| b.1 < fit) {
                    best = Some((l, fit));
                }
            }
            r_in += 0.02;
        }
        let (l, _) = best
            .unwrap_or_else(|| (self.split(t, place, (ra + rb) / 2.0, 0.0, widen, rb).expect("a thin layout"), 0.0));
        let fit = fit_of(&l, AREA_CELL);
        (l, fit)
    }

    /// T regions beyond `r_in`, the work area `widen` beyond their angles on either side,
    /// their outer arc at `rb`, each region `spread` wide (at most; less where its share
    /// of the sector is narrower). Spread: each in its slot of the sector; side by side:
    /// one after another about the sector's middle.
    fn split(
        &self,
        t: usize,
        place: ArmRegions,
        r_in: Real,
        spread: Real,
        widen: Real,
        rb: Real,
    ) -> Option<SiteLayout> {
        let ra = self.radii[0];
        let [a0, a1] = self.angles;
        let gap = 2.0 * (SITE_GAP / r_in).min(1.0);
        let (slot, width) = match place {
            ArmRegions::Spread => {
                let slot = (a1 - a0) / t as Real;
                (slot, spread.min(slot - gap))
            }
            ArmRegions::SideBySide => {
                let width = spread.min((a1 - a0 - t as Real * gap) / t as Real);
                (width + gap, width)
            }
        };
        let width = width.max(1e-3);
        // Region j's middle: its slot's from the sector's start, or in the group about the
        // sector's middle.
        let middle = |j: usize| match place {
            ArmRegions::Spread => a0 + (j as Real + 0.5) * slot,
            ArmRegions::SideBySide => (a0 + a1) / 2.0 + (j as Real - (t - 1) as Real / 2.0) * slot,
        };
        // The chord must stay in the sector.
        if r_in * (width / 2.0).cos() < ra + 0.02 || r_in - SITE_GAP <= ra + 0.05 {
            return None;
        }
        let round = |v: Real| {
            let r = (v * 1e6).round() / 1e6;
            if r == 0.0 {
                0.0
            } else {
                r
            }
        };
        let at = |r: Real, a: Real| [round(self.centre.x + r * a.cos()), round(self.centre.y + r * a.sin())];
        let mut points = Vec::with_capacity(t);
        let mut regions = Vec::with_capacity(t);
        let mut spans = Vec::with_capacity(t);
        for j in 0..t {
            let c = middle(j);
            let (f0, f1) = (c - width / 2.0, c + width / 2.0);
            spans.push([f0 - widen, f1 + widen]);
            let arcs = (width / 10f64.to_radians()).ceil().max(1.0) as usize;
            let mut v = vec![at(r_in, f1), at(r_in, f0)];
            for k in 0..=arcs {
                v.push(at(rb, f0 + width * k as Real / arcs as Real));
            }
            let poly = ConvexPolygon::new(&v.iter().map(|p| Point::new(p[0], p[1])).collect::<Vec<_>>()).ok()?;
            if poly.vertices().len() != v.len() {
                return None;
            }
            points.push(v);
            regions.push(poly);
        }
        Some(SiteLayout {
            centre: self.centre,
            radii: [ra, r_in - SITE_GAP],
            angles: self.angles,
            spans,
            points,
            regions,
        })
    }
}

/// A layout on an arm's site: the work area (a band of the sector less 5 cm around the
/// regions) and the regions beyond it.
#[derive(Clone, Debug)]
pub struct SiteLayout {
    /// The sector's centre.
    pub centre: Point,
    /// The work area's radii.
    pub radii: [Real; 2],
    /// The work area's angles (the sector's).
    pub angles: [Real; 2],
    /// The regions' vertices as written (CCW, rounded to a micrometre).
    pub points: Vec<Vec<[Real; 2]>>,
    /// The regions.
    pub regions: Vec<ConvexPolygon>,
    /// The angles about the centre, `[from, to]`, the work area lies at: each region's
    /// own, widened as far as the objects need (`ArmSite::layout`).
    pub spans: Vec<[Real; 2]>,
}

impl SiteLayout {
    /// Whether a disc of `radius` about `x` lies wholly in the work area.
    pub fn holds(&self, x: &Point, radius: Real) -> bool {
        let d = x - self.centre;
        let r = d.norm();
        if r < self.radii[0] + radius || r > self.radii[1] - radius {
            return false;
        }
        let a = d.y.atan2(d.x);
        let off = (a - self.angles[0]).rem_euclid(TAU);
        if off > self.angles[1] - self.angles[0] {
            return false;
        }
        let inset = radius / r;
        if !self.spans.iter().any(|[f0, f1]| {
            let o = (a - f0).rem_euclid(TAU);
            o >= inset && o <= f1 - f0 - inset
        }) {
            return false;
        }
        // Clear of both sides' rays from the centre.
        for a in self.angles {
            let u = Vector::new(a.cos(), a.sin());
            let along = u.dot(&d);
            let dist = if along >= 0.0 { (u.x * d.y - u.y * d.x).abs() } else { r };
            if dist < radius {
                return false;
            }
        }
        self.regions.iter().all(|p| p.distance(x) >= SITE_GAP + radius)
    }

    /// The area where a reference point of a disc of `radius` may lie, counted on polar
    /// cells about `cell` across.
    pub fn work_area(&self, radius: Real, cell: Real) -> Real {
        let [r0, r1] = self.radii;
        let span = self.angles[1] - self.angles[0];
        let nr = ((r1 - r0) / cell).ceil().max(1.0) as usize;
        let dr = (r1 - r0) / nr as Real;
        let mut area = 0.0;
        for i in 0..nr {
            let r = r0 + (i as Real + 0.5) * dr;
            let na = (span * r / cell).ceil().max(1.0) as usize;
            let da = span / na as Real;
            for k in 0..na {
                let a = self.angles[0] + (k as Real + 0.5) * da;
                if self.holds(&(self.centre + Vector::new(a.cos(), a.sin()) * r), radius) {
                    area += r * dr * da;
                }
            }
        }
        area
    }

    /// The work area's bounding box `[x0, x1, y0, y1]`.
    pub fn bounds(&self) -> [Real; 4] {
        let r = self.radii[1];
        let (mut lo, mut hi) =
            (Point::new(Real::INFINITY, Real::INFINITY), Point::new(-Real::INFINITY, -Real::INFINITY));
        let steps = 360;
        for k in 0..=steps {
            let a = self.angles[0] + (self.angles[1] - self.angles[0]) * k as Real / steps as Real;
            for rr in [self.radii[0], r] {
                let p = self.centre + Vector::new(a.cos(), a.sin()) * rr;
                lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
            }
        }
        [lo.x, hi.x, lo.y, hi.y]
    }
}
