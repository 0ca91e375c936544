//! The legend: what the colours, dots, lines and numbers of a picture mean.

use super::colours::{Colours, ARM, GRASP, HIGHLIGHT, INK, MUTED, PUSH, REACH, SHARED, TRANSIT};
use super::reach::reach_words;
use super::strokes::{arrow, dashed};
use super::text::{boxed_label, label, text_width, wrap, Area};
use super::view::LEGEND_WIDTH;
use plotters::prelude::*;
use pushgrasp_core::State;

/// A legend item for another medium: its glyph's name, the glyph's fill and edge colours if
/// it has them, and the words.
pub(crate) type LegendEntry = (&'static str, Option<(RGBColor, RGBColor)>, String);

/// At most this many actions carry a number; more are thinned to every k-th.
const MAX_NUMBERS: usize = 30;
/// At most this many regions are listed one by one.
const MAX_REGIONS: usize = 12;
const SIZE: u32 = 12;
const HEADING: u32 = 13;
const LINE: i32 = 15;
/// Pixels left of an item's words, for its glyph.
const GLYPH: i32 = 38;

/// Which actions of a plan of `n` carry their number: all when few, else the first, every
/// `every`-th and the last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Numbering {
    pub n: usize,
    pub every: usize,
}

impl Numbering {
    pub fn new(n: usize) -> Numbering {
        let every = std::iter::successors(Some(1usize), |&e| {
            let next = if e.to_string().starts_with('2') { e / 2 * 5 } else { e * 2 };
            Some(next)
        })
        .find(|&e| n / e + 2 <= MAX_NUMBERS || n <= MAX_NUMBERS)
        .unwrap_or(1);
        Numbering { n, every }
    }

    /// Whether action `i` (0-based) carries its number (`i + 1`).
    pub fn shows(&self, i: usize) -> bool {
        self.every == 1 || i == 0 || i + 1 == self.n || (i + 1) % self.every == 0
    }

    fn words(&self) -> String {
        if self.every == 1 {
            "1, 2, 3, ...: the actions in order, at where each begins".to_string()
        } else {
            let nth = if self.every % 10 == 2 && self.every % 100 != 12 { "nd" } else { "th" };
            format!(
                "numbers: the actions in order, at where each begins; the first, every {}{nth} and the last",
                self.every
            )
        }
    }
}

/// What a picture shows, which decides what its legend explains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Kind {
    /// A scene's state alone.
    State,
    /// A whole plan over its final state.
    Plan(Numbering),
    /// One step of a plan.
    Steps(Numbering),
    /// The replay page: a plan played, its actions drawn as they come.
    Replay,
}

#[derive(Clone, Copy, Debug)]
enum Glyph {
    Heading,
    Swatch { fill: RGBColor, edge: RGBColor },
    Faint(RGBColor),
    Dot,
    Transit,
    Grasp,
    Push,
    Highlight,
    Number,
    Reach,
    Base,
    Home,
    EndEffector,
}

/// A legend: glyphs and what they mean.
pub(super) struct Legend {
    items: Vec<(Glyph, String)>,
}

/// What region `j` accepts, in words: "41 of category 0, 10 of category 1", or with many
/// categories "30 objects of 30 categories".
pub(super) fn capacity_words(scene: &State, j: usize) -> String {
    let cap = &scene.regions()[j].capacity;
    let taken: Vec<(usize, usize)> = cap.iter().copied().enumerate().filter(|&(_, n)| n > 0).collect();
    let total = taken.iter().fold(0usize, |a, &(_, n)| a.saturating_add(n));
    match taken.len() {
        0 => "nothing".to_string(),
        _ if scene.categories() == 1 => plural(total, "object", "objects"),
        1..=3 => taken.iter().map(|(k, n)| format!("{n} of category {k}")).collect::<Vec<_>>().join(", "),
        m => format!("{} of {m} categories", plural(total, "object", "objects")),
    }
}

pub(super) fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

impl Legend {
    pub fn new(scene: &State, colours: &Colours, kind: Kind) -> Legend {
        let mut items: Vec<(Glyph, String)> = Vec::new();
        let mut count = vec![0usize; scene.categories().max(1)];
        for o in scene.objects() {
            if let Some(c) = count.get_mut(o.category) {
                *c += 1;
            }
        }
        if colours.by_region {
            items.push((
                Glyph::Heading,
                format!("Objects: {} categories, each coloured as the region that accepts it", scene.categories()),
            ));
            for (j, r) in scene.regions().iter().enumerate().take(MAX_REGIONS) {
                let n: usize = (0..count.len()).filter(|&k| colours.takers[k] == [j]).map(|k| count[k]).sum();
                let fill = colours.region[j];
                items.push((
                    Glyph::Swatch { fill, edge: INK },
                    format!("for {}: {}", r.id, plural(n, "object", "objects")),
                ));
            }
            let shared: usize = (0..count.len()).filter(|&k| colours.takers[k].len() != 1).map(|k| count[k]).sum();
            if shared > 0 {
                let words = format!("accepted by several regions: {}", plural(shared, "object", "objects"));
                items.push((Glyph::Swatch { fill: SHARED, edge: INK }, words));
            }
        } else if scene.categories() <= 1 {
            items.push((Glyph::Heading, "Objects, all of one category".to_string()));
            let fill = colours.category[0];
            items.push((Glyph::Swatch { fill, edge: INK }, plural(scene.objects().len(), "object", "objects")));
        } else {
            items.push((Glyph::Heading, "Objects, coloured by category".to_string()));
            for (k, &n) in count.iter().enumerate() {
                let fill = colours.category[k];
                items.push((
                    Glyph::Swatch { fill, edge: INK },
                    format!("category {k}: {}", plural(n, "object", "objects")),
                ));
            }
        }
        items.push((
            Glyph::Dot,
            "dot: the reference point (the pose); an object is in a region when its dot is, whatever its outline covers"
                .to_string(),
        ));
        match kind {
            Kind::Scene | Kind::Replay => {}
            Kind::Plan(_) => items.push((Glyph::Faint(colours.category[0]), "faint: where the objects started".into())),
            Kind::Steps(_) => items.push((Glyph::Faint(colours.category[0]), "faint: before this step".into())),
        }

        let strips =
            !colours.by_region && scene.regions().iter().any(|r| r.capacity.iter().filter(|&&n| n > 0).count() > 1);
        items.push((
            Glyph::Heading,
            if strips {
                "Regions, tinted by what they accept; the strip under a name: the categories' shares"
            } else {
                "Regions, tinted by what they accept"
            }
            .to_string(),
        ));
        for (j, r) in scene.regions().iter().enumerate().take(MAX_REGIONS) {
            let glyph = Glyph::Swatch { fill: colours.region_fill[j], edge: colours.region_edge[j] };
            items.push((glyph, format!("{} accepts {}", r.id, capacity_words(scene, j))));
        }
        if scene.regions().len() > MAX_REGIONS {
            items.push((Glyph::Heading, format!("and {} more regions", scene.regions().len() - MAX_REGIONS)));
        }

        if kind != Kind::Scene {
            items.push((Glyph::Heading, "Actions".to_string()));
            match kind {
                Kind::Steps(_) => items.push((Glyph::Highlight, "this step's action; earlier ones faint".to_string())),
                Kind::Replay => {
                    items.push((Glyph::Highlight, "the current step's action; earlier ones faint".to_string()));
                    items.push((Glyph::EndEffector, "the end effector".to_string()));
                }
                _ => {}
            }
            if let Kind::Plan(numbering) | Kind::Steps(numbering) = kind {
                items.push((Glyph::Number, numbering.words()));
            }
            items.push((Glyph::Transit, "transit: the end effector moving between actions".to_string()));
            items.push((Glyph::Grasp, "grasp: lifted at the ring, set down at the dot".to_string()));
            items.push((
                Glyph::Push,
                format!(
                    "push: the bar ({:.0} x {:.0} cm, to scale) at its start, moved along the arrow",
                    scene.pusher().width * 100.0,
                    scene.pusher().thickness * 100.0
                ),
            ));
        }

        items.push((Glyph::Heading, "Robot".to_string()));
        items.push((Glyph::Reach, reach_words(scene)));
        items.push((Glyph::Base, "the robot's base".to_string()));
        items.push((Glyph::Home, "home: where the end effector starts".to_string()));
        if scene.reach().arm().is_some() && matches!(kind, Kind::Plan(_) | Kind::Steps(_)) {
            items.push((
                Glyph::Faint(ARM),
                "faint bands: the arm's links from above as a numbered action begins".into(),
            ));
        }

        Legend { items }
    }

    /// The items with their words broken into the legend's lines.
    fn lines(&self) -> impl Iterator<Item = (Glyph, Vec<String>)> + '_ {
        self.items.iter().map(|(g, words)| match g {
            Glyph::Heading => (*g, wrap(words, HEADING, f64::from(LEGEND_WIDTH))),
            _ => (*g, wrap(words, SIZE, f64::from(LEGEND_WIDTH) - f64::from(GLYPH))),
        })
    }

    /// The items for another medium (the replay page): the glyph's name, its colours
    /// (fill and edge, where it has them) and the words.
    pub fn entries(&self) -> Vec<LegendEntry> {
        let entry = |g: &Glyph| match *g {
            Glyph::Heading => ("heading", None),
            Glyph::Swatch { fill, edge } => ("swatch", Some((fill, edge))),
            Glyph::Faint(c) => ("faint", Some((c, INK))),
            Glyph::Dot => ("dot", None),
            Glyph::Transit => ("transit", None),
            Glyph::Grasp => ("grasp", None),
            Glyph::Push => ("push", None),
            Glyph::Highlight => ("highlight", None),
            Glyph::Number => ("number", None),
            Glyph::Reach => ("reach", None),
            Glyph::Base => ("base", None),
            Glyph::Home => ("home", None),
            Glyph::EndEffector => ("ee", None),
        };
        self.items
            .iter()
            .map(|(g, words)| {
                let (name, colours) = entry(g);
                (name, colours, words.clone())
            })
            .collect()
    }

    /// Its height in pixels.
    pub fn height(&self) -> u32 {
        let mut y = 0;
        for (k, (g, lines)) in self.lines().enumerate() {
            y += gap_before(k, &g) + LINE * lines.len() as i32 + 3;
        }
        y.max(0) as u32
    }

    /// Draws it with its top left at `at`.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &Area<DB>,
        raster: bool,
        at: (i32, i32),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let mut y = at.1;
        for (k, (g, lines)) in self.lines().enumerate() {
            y += gap_before(k, &g);
            let (x, size, colour) = match g {
                Glyph::Heading => (at.0, HEADING, INK),
                _ => (at.0 + GLYPH, SIZE, MUTED),
            };
            draw_glyph(root, raster, g, (at.0, y + LINE / 2))?;
            for (i, line) in lines.iter().enumerate() {
                label(root, raster, line, (x, y + LINE * i as i32), size, &colour)?;
            }
            y += LINE * lines.len() as i32 + 3;
        }
        Ok(())
    }
}

fn gap_before(k: usize, g: &Glyph) -> i32 {
    match g {
        Glyph::Heading if k > 0 => 10,
        _ => 0,
    }
}

/// An item's glyph, in the 32 pixels from `x`, centred on height `cy`.
fn draw_glyph<DB: DrawingBackend>(
    root: &Area<DB>,
    raster: bool,
    g: Glyph,
    (x, cy): (i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let square = |fill: ShapeStyle, edge: ShapeStyle| -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.draw(&Rectangle::new([(x + 9, cy - 6), (x + 23, cy + 6)], fill))?;
        root.draw(&Rectangle::new([(x + 9, cy - 6), (x + 23, cy + 6)], edge))
    };
    match g {
        Glyph::Heading => Ok(()),
        Glyph::Swatch { fill, edge } => square(fill.filled(), edge.mix(0.85).stroke_width(1)),
        Glyph::Faint(c) => square(c.mix(0.18).filled(), INK.mix(0.25).stroke_width(1)),
        Glyph::Dot => {
            square(RGBColor(200, 200, 200).filled(), INK.mix(0.85).stroke_width(1))?;
            root.draw(&Circle::new((x + 16, cy), 2, INK.filled()))
        }
        Glyph::Transit => {
            root.draw(&PathElement::new(vec![(x + 2, cy), (x + 30, cy)], TRANSIT.mix(0.7).stroke_width(1)))
        }
        Glyph::Grasp => {
            dashed(root, &[(x + 4, cy), (x + 28, cy)], GRASP.mix(0.8).stroke_width(1), 6, 4)?;
            root.draw(&Circle::new((x + 4, cy), 3, GRASP.stroke_width(1)))?;
            root.draw(&Circle::new((x + 28, cy), 3, GRASP.filled()))
        }
        Glyph::Push => {
            root.draw(&Rectangle::new([(x + 2, cy - 7), (x + 5, cy + 7)], PUSH.mix(0.9).filled()))?;
            arrow(root, (x + 4, cy), (x + 31, cy), PUSH.stroke_width(3), 8.0)
        }
        Glyph::Highlight => arrow(root, (x + 2, cy), (x + 31, cy), HIGHLIGHT.stroke_width(4), 9.0),
        Glyph::Number => {
            let w = text_width("7", 11).round() as i32;
            boxed_label(root, raster, "7", (x + 16 - w / 2, cy - 6), 11, &INK)?;
            root.draw(&Rectangle::new([(x + 16 - w / 2 - 2, cy - 7), (x + 16 + w - w / 2 + 2, cy + 7)], INK.mix(0.4)))
        }
        Glyph::Reach => dashed(root, &[(x + 1, cy), (x + 31, cy)], REACH.stroke_width(1), 8, 5),
        Glyph::Base => root.draw(&Rectangle::new([(x + 11, cy - 5), (x + 21, cy + 5)], INK.filled())),
        Glyph::Home => root.draw(&Cross::new((x + 16, cy), 5, INK.stroke_width(2))),
        Glyph::EndEffector => root.draw(&Circle::new((x + 16, cy), 5, INK.stroke_width(2))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbering_thins_to_at_most_thirty_numbers_and_keeps_the_ends() {
        for n in [0, 1, 2, 29, 30, 31, 45, 60, 99, 100, 137, 1000, 4321] {
            let numbering = Numbering::new(n);
            let shown: Vec<usize> = (0..n).filter(|&i| numbering.shows(i)).collect();
            assert!(shown.len() <= MAX_NUMBERS, "{n}: {} numbers (every {})", shown.len(), numbering.every);
            if n > 0 {
                assert_eq!(shown.first(), Some(&0), "{n}");
                assert_eq!(shown.last(), Some(&(n - 1)), "{n}");
            }
            if n <= MAX_NUMBERS {
                assert_eq!(shown.len(), n, "{n}: all are numbered when few");
            } else {
                // Not thinned more than needed: the next smaller step would show too many.
                assert!(shown.len() >= MAX_NUMBERS / 3, "{n}: only {}", shown.len());
            }
        }
        assert_eq!(Numbering::new(45).every, 2);
        assert_eq!(Numbering::new(100).every, 5);
        assert_eq!(Numbering::new(1000).every, 50);
    }
}
