//! Waterfalls that print (issue #22, items 2 and 6): the print default is the colour map, its
//! order lines marked outside the data; the 3-D view names its amplitude axis with its unit,
//! has 4 to 6 ticks on every axis (at two columns; a one-column 3-D box holds at least 3), fills
//! its panel and names the orders off the surface; one column holds full-width panels; and the
//! text of every waterfall is clean (no overlaps, nothing over the data), in both views at
//! both sizes.
use super::*;
use gearscope::figures::WaterfallView;
use gearscope_render::scene::{
    axes_ticks, panel_layouts, scene_text_boxes, text_layout_problems, typeset, AxisKind,
    PanelKind, PanelLayout, TextBox,
};
use gearscope_render::vector::Item;
use gearscope_render::MIN_TEXT_PT;

const WATERFALLS: [FigureKind; 3] = [
    FigureKind::WaterfallOmega,
    FigureKind::WaterfallB,
    FigureKind::WaterfallEr,
];

/// The tick labels an axis needs to be read (a journal's style sheet: 4 to 6).
const TICKS: std::ops::RangeInclusive<usize> = 4..=6;
/// The fewest tick labels a 3-D axis shows at one column, where a short edge cannot hold 4
/// labels of 7 pt apart (the print default there is the colour map, which has 4 to 6).
const TICKS_3D_ONE_COLUMN: usize = 3;
/// The share of a panel that its drawing (data, axes, text) spans at least.
const FILLED: f32 = 0.75;
/// The same for the 3-D view at one column: its box, seen from above at an angle, cannot
/// fill a panel 85 mm wide and 42 mm tall (measured 0.67; the print default there is the
/// colour map, held to [`FILLED`]).
const FILLED_3D_ONE_COLUMN: f32 = 0.62;
/// The widest an order line over the data may be drawn [pt], unless it is translucent.
const THIN_PT: f32 = 0.5;

/// A waterfall figure drawn in one view at one printed size.
struct Viewed {
    kind: FigureKind,
    size: &'static str,
    view: WaterfallView,
    print: PrintSize,
    typography: Typography,
    figure: Figure,
    drawing: Drawing,
}

impl Viewed {
    fn name(&self) -> String {
        format!(
            "{} ({:?} view) at {}",
            self.kind.name(),
            self.view,
            self.size
        )
    }
}

/// Every waterfall in the 3-D view (`paper`) and the colour map (`top`), at both printed
/// sizes (built once per test process; one data set, so each sweep runs once).
fn both_views() -> &'static [Viewed] {
    static ALL: OnceLock<Vec<Viewed>> = OnceLock::new();
    ALL.get_or_init(|| {
        let params = common::defaults();
        let mut data = FigureData::new(&params, FigureSettings::default());
        let mut out = Vec::new();
        for size in SIZES {
            let print = PrintSize::parse(size, 300.0, false).expect("print size");
            for view in [WaterfallView::Paper, WaterfallView::Top] {
                data.settings.print_width_mm = Some(print.width_mm);
                data.settings.waterfall_view = view;
                for kind in WATERFALLS {
                    let figure =
                        build(kind, &mut data).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
                    // As `figure` lays it out (one column: as tall as its rows).
                    let print = print.fitted_to(&figure.scene);
                    let typography = print.typography();
                    let drawing = scene_drawing(&figure.scene, print.size_px(), &typography);
                    out.push(Viewed {
                        kind,
                        size,
                        view,
                        print,
                        typography,
                        figure,
                        drawing,
                    });
                }
            }
        }
        out
    })
}

/// A figure to check: its name, size, scene layout and drawing.
struct Case<'a> {
    name: String,
    size: &'static str,
    print: &'a PrintSize,
    typography: &'a Typography,
    figure: &'a Figure,
    drawing: &'a Drawing,
}

/// The fixture's waterfalls (the print default) and both views of each.
fn cases() -> Vec<Case<'static>> {
    let fixture = printed_of(&WATERFALLS).map(|p| Case {
        name: format!("{} (print default)", p.name()),
        size: p.size,
        print: &p.print,
        typography: &p.typography,
        figure: &p.figure,
        drawing: &p.drawing,
    });
    let viewed = both_views().iter().map(|v| Case {
        name: v.name(),
        size: v.size,
        print: &v.print,
        typography: &v.typography,
        figure: &v.figure,
        drawing: &v.drawing,
    });
    fixture.chain(viewed).collect()
}

impl Case<'_> {
    fn layouts(&self) -> Vec<PanelLayout> {
        panel_layouts(&self.figure.scene, self.print.size_px(), self.typography)
    }

    fn text_boxes(&self) -> Vec<TextBox> {
        scene_text_boxes(&self.figure.scene, self.print.size_px(), self.typography)
    }

    fn texts(&self) -> Vec<String> {
        self.drawing.texts().map(|t| t.text.clone()).collect()
    }
}

#[test]
fn printed_waterfalls_are_colour_maps_by_default() {
    // In print every waterfall reads better from above (the 3-D view hides the spectra
    // behind tall ones); `--view paper` keeps the 3-D view.
    for p in printed_of(&WATERFALLS) {
        for (i, panel) in p.figure.scene.panels.iter().enumerate() {
            assert!(
                matches!(&panel.kind, PanelKind::Plot(plot) if plot.cells.is_some()),
                "{}: panel {i} is not a colour map (the print default)",
                p.name()
            );
        }
    }
}

#[test]
fn every_waterfall_axis_has_four_to_six_tick_labels() {
    let mut problems = Vec::new();
    for c in cases() {
        let texts = c.texts();
        let size = c.print.size_px();
        // The colour maps' axes and colour bars, as the overlay lays them out.
        for axis in axes_ticks(&c.figure.scene, size, c.typography) {
            let n = axis.ticks.len();
            if !TICKS.contains(&n) {
                problems.push(format!(
                    "{}: panel {} {:?} axis \"{}\" has {n} ticks {:?}",
                    c.name, axis.panel, axis.axis, axis.label, axis.ticks
                ));
            }
        }
        // The 3-D boxes' axes, as the renderer lays them out and the drawing shows them.
        for (i, layout) in c.layouts().iter().enumerate() {
            let fewest = if c.size == "one-column" {
                TICKS_3D_ONE_COLUMN
            } else {
                *TICKS.start()
            };
            for axis in &layout.axes_3d {
                let n = axis.ticks.len();
                if n < fewest || n > *TICKS.end() {
                    problems.push(format!(
                        "{}: panel {i} 3-D axis {} \"{}\" has {n} ticks {:?}",
                        c.name, axis.axis, axis.name, axis.ticks
                    ));
                }
                for t in &axis.ticks {
                    if !texts.contains(t) {
                        problems.push(format!(
                            "{}: panel {i} tick \"{t}\" of 3-D axis {} is not drawn",
                            c.name, axis.axis
                        ));
                    }
                }
            }
            if matches!(c.figure.scene.panels[i].kind, PanelKind::Waterfall(_)) {
                let axes: Vec<usize> = layout.axes_3d.iter().map(|a| a.axis).collect();
                if axes.len() != 3 {
                    problems.push(format!("{}: panel {i} draws 3-D axes {axes:?}", c.name));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn waterfall_amplitude_axes_are_named_with_their_unit() {
    let mut problems = Vec::new();
    for c in cases() {
        let texts = c.texts().join("\n");
        let named = |name: &str| !name.is_empty() && name.contains('[') && name.ends_with(']');
        for (i, layout) in c.layouts().iter().enumerate() {
            if !matches!(c.figure.scene.panels[i].kind, PanelKind::Waterfall(_)) {
                continue;
            }
            match layout.axes_3d.iter().find(|a| a.axis == 1) {
                Some(a) if named(&a.name) => {
                    // Drawn, though perhaps set in two lines.
                    if !a.name.split_whitespace().all(|w| texts.contains(w)) {
                        problems.push(format!("{}: panel {i}: \"{}\" not drawn", c.name, a.name));
                    }
                }
                other => problems.push(format!(
                    "{}: panel {i}: the amplitude axis is named {:?}",
                    c.name,
                    other.map(|a| &a.name)
                )),
            }
        }
        // A colour map names the amplitude on its colour bar.
        let size = c.print.size_px();
        for (i, panel) in c.figure.scene.panels.iter().enumerate() {
            if let PanelKind::Plot(p) = &panel.kind {
                let bar = axes_ticks(&c.figure.scene, size, c.typography)
                    .into_iter()
                    .find(|a| a.panel == i && a.axis == AxisKind::ColourBar);
                match bar {
                    Some(b) if named(&b.label) => {}
                    other => problems.push(format!(
                        "{}: panel {i} (cells: {}): the colour bar is named {:?}",
                        c.name,
                        p.cells.is_some(),
                        other.map(|b| b.label)
                    )),
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The bounding box (left, top, right, bottom) of points.
fn bounds<'p>(points: impl IntoIterator<Item = &'p [f32; 2]>) -> Option<[f32; 4]> {
    let mut b = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
    for p in points {
        if p[0].is_finite() && p[1].is_finite() {
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        }
    }
    (b[0] <= b[2]).then_some(b)
}

fn union(a: Option<[f32; 4]>, b: [f32; 4]) -> [f32; 4] {
    match a {
        None => b,
        Some(a) => [
            a[0].min(b[0]),
            a[1].min(b[1]),
            a[2].max(b[2]),
            a[3].max(b[3]),
        ],
    }
}

fn area(r: [f32; 4]) -> f32 {
    (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0)
}

fn inside(p: [f32; 2], r: [f32; 4]) -> bool {
    (r[0]..=r[2]).contains(&p[0]) && (r[1]..=r[3]).contains(&p[1])
}

#[test]
fn map_order_lines_leave_the_data_uncovered() {
    // In a colour map the order lines must not hide the ridges they name (fₘ lies on the
    // fₘ ridge): over the data they may only be thin and translucent dashes, or be marked
    // outside it.
    let mut problems = Vec::new();
    let mut maps = 0;
    for c in cases() {
        for (i, layout) in c.layouts().iter().enumerate() {
            let PanelKind::Plot(plot) = &c.figure.scene.panels[i].kind else {
                continue;
            };
            if plot.cells.is_none() {
                continue;
            }
            maps += 1;
            let frame = layout.data_pt;
            // The data: the (opaque) cells drawn inside the frame.
            let mut data: Option<[f32; 4]> = None;
            // Stroked paths: (points, width, alpha, drawn in the frame's clip: a data line).
            let mut lines: Vec<(&[[f32; 2]], f32, f32, bool)> = Vec::new();
            let mut in_frame = false;
            for item in &c.drawing.items {
                match item {
                    Item::BeginClip { rect_pt } => {
                        in_frame = rect_pt
                            .iter()
                            .zip(&frame)
                            .all(|(a, b)| (a - b).abs() < 0.05);
                    }
                    Item::EndClip => in_frame = false,
                    Item::Rect { rect_pt, fill }
                        if fill[3] >= 0.999
                            && inside([rect_pt[0], rect_pt[1]], frame)
                            && inside([rect_pt[2], rect_pt[3]], frame) =>
                    {
                        data = Some(union(data, *rect_pt));
                    }
                    Item::Path {
                        points,
                        stroke: Some(s),
                        ..
                    } => lines.push((points.as_slice(), s.width_pt, s.color[3], in_frame)),
                    _ => {}
                }
            }
            let Some(data) = data else {
                problems.push(format!("{}: panel {i} draws no cells", c.name));
                continue;
            };
            // The data less half a point each side (a mark may touch its edge).
            let core = [data[0] + 0.5, data[1] + 0.5, data[2] - 0.5, data[3] - 0.5];
            for (points, width, alpha, data_line) in lines {
                // Where the path runs: its points and points along its segments.
                let over = points.windows(2).any(|w| {
                    (0..=8).any(|k| {
                        let t = k as f32 / 8.0;
                        let p = [
                            w[0][0] + t * (w[1][0] - w[0][0]),
                            w[0][1] + t * (w[1][1] - w[0][1]),
                        ];
                        inside(p, core)
                    })
                });
                if !over {
                    continue;
                }
                let long = bounds(points.iter()).is_some_and(|b| {
                    let (w, h) = (b[2] - b[0], b[3] - b[1]);
                    // A dash is short against the data.
                    (w * w + h * h).sqrt() > 0.05 * (data[3] - data[1]).max(data[2] - data[0])
                });
                // Data lines (the order lines) may only be thin, translucent dashes; other
                // lines over the data (a marker's line) only faint ones, as the grid is.
                let covers = if data_line {
                    width > THIN_PT || alpha >= 1.0 || long
                } else {
                    alpha >= 0.5
                };
                if covers {
                    problems.push(format!(
                        "{}: panel {i}: a line over the data ({width:.2} pt, alpha {alpha:.2}, {} points from {:?})",
                        c.name,
                        points.len(),
                        points.first()
                    ));
                }
            }
            // Each order is still named.
            let texts = c.texts();
            let names = plot
                .end_labels
                .iter()
                .map(|(_, name, _)| name)
                .chain(plot.markers.iter().map(|m| &m.label));
            for name in names {
                if !texts.contains(&typeset(name)) {
                    problems.push(format!("{}: panel {i}: order \"{name}\" not named", c.name));
                }
            }
        }
    }
    assert!(maps > 0, "no colour map was checked");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn waterfall_drawings_fill_their_panels() {
    // What a panel draws (data, axes, text) spans most of it: no wide empty margins.
    let mut problems = Vec::new();
    for c in cases() {
        let layouts = c.layouts();
        let mut spans: Vec<Option<[f32; 4]>> = vec![None; layouts.len()];
        let mut add = |b: [f32; 4]| {
            let centre = [0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])];
            if let Some(k) = layouts.iter().position(|l| inside(centre, l.panel_pt)) {
                spans[k] = Some(union(spans[k], b));
            }
        };
        for item in &c.drawing.items {
            let b = match item {
                Item::Path { points, .. } => bounds(points.iter()),
                Item::Region { rings, .. } => bounds(rings.iter().flatten()),
                Item::Rect { rect_pt, .. } => Some(*rect_pt),
                Item::Dots { centres, .. } => bounds(centres.iter()),
                _ => None,
            };
            if let Some(b) = b {
                add(b);
            }
        }
        for t in c.text_boxes() {
            add(t.rect_pt);
        }
        for (i, (layout, span)) in layouts.iter().zip(&spans).enumerate() {
            let share = span.map_or(0.0, |s| area(s) / area(layout.panel_pt));
            let wanted = if c.name.contains("(Paper view) at one-column") {
                FILLED_3D_ONE_COLUMN
            } else {
                FILLED
            };
            if share < wanted {
                problems.push(format!(
                    "{}: panel {i} draws over {:.0} % of its area (at least {:.0} %): {span:?} in {:?}",
                    c.name,
                    100.0 * share,
                    100.0 * wanted,
                    layout.panel_pt
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn one_column_waterfalls_have_full_width_panels() {
    // Two panels 42 mm wide cannot be read: at one column each panel spans the width (or
    // panels are left out).
    let mut problems = Vec::new();
    for c in cases().into_iter().filter(|c| c.size == "one-column") {
        let width = c.drawing.size_pt[0];
        for (i, layout) in c.layouts().iter().enumerate() {
            let w = layout.panel_pt[2] - layout.panel_pt[0];
            if w < 0.8 * width {
                problems.push(format!(
                    "{}: panel {i} is {w:.0} pt wide in a figure of {width:.0} pt",
                    c.name
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Whether `p` lies inside the convex hull of `points`.
fn in_hull(p: [f32; 2], points: &[[f32; 2]]) -> bool {
    // Gift wrapping: the hull's corners in order.
    let mut pts: Vec<[f32; 2]> = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return false;
    }
    let cross = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f32; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let ordered: Vec<[f32; 2]> = if pass == 0 {
            pts.clone()
        } else {
            pts.iter().rev().copied().collect()
        };
        for q in ordered {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let n = hull.len();
    let sides: Vec<f32> = (0..n)
        .map(|k| cross(hull[k], hull[(k + 1) % n], p))
        .collect();
    sides.iter().all(|&s| s > 0.0) || sides.iter().all(|&s| s < 0.0)
}

#[test]
fn three_d_order_names_stay_off_the_box() {
    // The orders are named above the box, never over the surface (at one column too).
    let mut problems = Vec::new();
    let mut named = 0;
    for c in cases() {
        let boxes = c.text_boxes();
        for (i, layout) in c.layouts().iter().enumerate() {
            let PanelKind::Waterfall(wf) = &c.figure.scene.panels[i].kind else {
                continue;
            };
            for (_, name, _) in &wf.order_lines {
                let name = typeset(name);
                let in_panel = |b: &&TextBox| {
                    let r = b.rect_pt;
                    inside([0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3])], layout.panel_pt)
                };
                // A direct label reads "━ name" (a line mark, then the name).
                fn label_of(text: &str) -> &str {
                    text.trim_start_matches(|c: char| c == '━' || c.is_whitespace())
                }
                let Some(b) = boxes
                    .iter()
                    .filter(in_panel)
                    .find(|b| label_of(&b.text) == name)
                else {
                    problems.push(format!("{}: panel {i}: order \"{name}\" not named", c.name));
                    continue;
                };
                named += 1;
                let [l, t, r, btm] = b.rect_pt;
                let (cx, cy) = (0.5 * (l + r), 0.5 * (t + btm));
                let probes = [
                    [l, t],
                    [r, t],
                    [l, btm],
                    [r, btm],
                    [cx, cy],
                    [cx, btm],
                    [cx, t],
                ];
                if probes.iter().any(|&p| in_hull(p, &layout.box_corners_pt)) {
                    problems.push(format!(
                        "{}: panel {i}: \"{}\" at {:?} lies over the box",
                        c.name, b.text, b.rect_pt
                    ));
                }
            }
        }
    }
    assert!(named > 0, "no order name of a 3-D waterfall was checked");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn waterfall_text_is_clean_in_both_views() {
    // No text under 6 pt, off the canvas, over another or over the data, in either view.
    let mut problems = Vec::new();
    for v in both_views() {
        problems.extend(
            text_layout_problems(
                &v.figure.scene,
                v.print.size_px(),
                &v.typography,
                MIN_TEXT_PT,
            )
            .into_iter()
            .map(|p| format!("{}: {p}", v.name())),
        );
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
