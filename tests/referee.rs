//! What a referee and a journal's production editor check, on every figure at one and two
//! columns: events where they happen (`events.rs`), colours that survive print and colour
//! blindness (`palette.rs`), type and axes (`typography.rs`), waterfalls that print
//! (`waterfall.rs`). The figures are built once, at draft quality, and laid out as the
//! vector drawing the SVG and PDF are written from (points, origin top-left, y down).
mod common;
#[path = "referee/events.rs"]
mod events;
#[path = "referee/palette.rs"]
mod palette;
#[path = "referee/typography.rs"]
mod typography;
#[path = "referee/waterfall.rs"]
mod waterfall;

use gearscope::figures::{build, Figure, FigureData, FigureKind, FigureSettings, PrintSize};
use gearscope_render::scene::{scene_drawing, Typography};
use gearscope_render::vector::Drawing;
use std::sync::OnceLock;

/// One figure laid out at one printed size.
pub struct Printed {
    pub kind: FigureKind,
    /// `one-column` or `two-column`.
    pub size: &'static str,
    pub print: PrintSize,
    pub typography: Typography,
    pub figure: Figure,
    pub drawing: Drawing,
}

impl Printed {
    /// "impact-b at one-column", for messages.
    pub fn name(&self) -> String {
        format!("{} at {}", self.kind.name(), self.size)
    }
}

/// The printed sizes every check runs at.
pub const SIZES: [&str; 2] = ["one-column", "two-column"];

/// Every figure kind at both sizes (built once per test process; the runs are shared).
pub fn printed() -> &'static [Printed] {
    static ALL: OnceLock<Vec<Printed>> = OnceLock::new();
    ALL.get_or_init(|| {
        let params = common::defaults();
        let mut out = Vec::new();
        for size in SIZES {
            let print = PrintSize::parse(size, 300.0, false).expect("print size");
            let settings = FigureSettings {
                print_width_mm: Some(print.width_mm),
                ..FigureSettings::default()
            };
            let mut data = FigureData::new(&params, settings);
            for kind in FigureKind::ALL {
                let figure =
                    build(kind, &mut data).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
                // The printed size as `figure` lays it out (one column: as tall as its rows).
                let print = print.fitted_to(&figure.scene);
                let typography = print.typography();
                let drawing = scene_drawing(&figure.scene, print.size_px(), &typography);
                out.push(Printed {
                    kind,
                    size,
                    print,
                    typography,
                    figure,
                    drawing,
                });
            }
        }
        out
    })
}

/// The printed figures of `kinds`.
pub fn printed_of(kinds: &[FigureKind]) -> impl Iterator<Item = &'static Printed> + '_ {
    printed().iter().filter(move |p| kinds.contains(&p.kind))
}
