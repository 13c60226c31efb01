//! Events where they happen (issue #22, items 1 and 6): in the impact figures every contact
//! mark lies exactly on ±b at its located time, from the CSV and from the drawing's
//! coordinates; the δ(t) line has a point in every pixel column; each panel shows the
//! impact class its title names; time axes are relative; the drawn trajectory is the
//! analysed one; the Poincaré points are states at the section.
use super::*;
use gearscope_render::scene::{MarkerShape, PanelKind, Plot2d};
use gearscope_render::vector::Item;

const IMPACTS: [FigureKind; 3] = [
    FigureKind::ImpactOmega,
    FigureKind::ImpactB,
    FigureKind::ImpactEr,
];

/// How far [pt] a mark's centre may be from the ±b line it sits on.
const ON_LINE_PT: f32 = 0.25;
/// How far [pt] a mark's centre may be from the drawn δ(t) line (the vector line keeps each
/// pixel column's first, last, lowest and highest points, so the crossing itself may be
/// dropped: up to a pixel column, 0.24 pt at 300 dpi).
const ON_CURVE_PT: f32 = 0.5;

/// One row of an impact figure's CSV.
struct Row<'a> {
    value: &'a str,
    event: &'a str,
    t_s: f64,
    delta_m: f64,
    b: f64,
}

/// The CSV's rows, after checking its header and that every row has the header's width.
fn impact_rows(p: &Printed) -> Vec<Row<'_>> {
    let key = p
        .kind
        .axis()
        .expect("an impact figure has a swept quantity")
        .key;
    let mut lines = p.figure.csv.lines();
    let header = format!("{key},event,t_s,delta_m,b");
    assert_eq!(lines.next(), Some(header.as_str()), "{}: header", p.name());
    lines
        .enumerate()
        .map(|(i, line)| {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 5, "{}: row {} is `{line}`", p.name(), i + 2);
            let num = |s: &str| {
                s.parse::<f64>()
                    .unwrap_or_else(|e| panic!("{}: `{s}` in `{line}`: {e}", p.name()))
            };
            Row {
                value: f[0],
                event: f[1],
                t_s: num(f[2]),
                delta_m: num(f[3]),
                b: num(f[4]),
            }
        })
        .collect()
}

/// The rows of each panel, in panel order (the CSV lists the panels in turn).
fn by_panel<'r, 'a>(rows: &'r [Row<'a>]) -> Vec<Vec<&'r Row<'a>>> {
    let mut out: Vec<Vec<&Row>> = Vec::new();
    for r in rows {
        match out.last_mut() {
            Some(panel) if panel[0].value == r.value => panel.push(r),
            _ => out.push(vec![r]),
        }
    }
    out
}

/// The deflection [m] an event row crosses.
fn boundary(r: &Row, who: &str) -> f64 {
    match r.event {
        "separation" => r.b,
        "back-flank-hit" => -r.b,
        other => panic!("{who}: unknown event `{other}`"),
    }
}

fn marks<'r, 'a>(panel: &[&'r Row<'a>]) -> Vec<&'r Row<'a>> {
    panel
        .iter()
        .copied()
        .filter(|r| r.event != "trace")
        .collect()
}

/// The plot panels of a figure's scene, in order (one clip block each in the drawing).
fn plots(p: &Printed) -> Vec<&Plot2d> {
    p.figure
        .scene
        .panels
        .iter()
        .filter_map(|panel| match &panel.kind {
            PanelKind::Plot(plot) => Some(plot),
            _ => None,
        })
        .collect()
}

/// What a plot's data area holds in the drawing (the items between a clip and its end).
#[derive(Default)]
struct Block {
    rect: [f32; 4],
    /// Open polylines, as painted.
    lines: Vec<Vec<[f32; 2]>>,
    /// Each mark's possible centres: a disc's centre; a polygon's vertex mean and its
    /// bounding box's centre (the anchor a renderer may use for a triangle).
    marks: Vec<Vec<[f32; 2]>>,
}

impl Block {
    /// The y [pt] of the horizontal two-point lines (the ±b lines).
    fn flat_ys(&self) -> Vec<f32> {
        self.lines
            .iter()
            .filter(|l| l.len() == 2 && (l[0][1] - l[1][1]).abs() < 1e-3)
            .map(|l| l[0][1])
            .collect()
    }

    /// The longest polyline: the δ(t) trace.
    fn trace(&self) -> &[[f32; 2]] {
        self.lines
            .iter()
            .max_by_key(|l| l.len())
            .map_or(&[][..], |l| l.as_slice())
    }
}

fn blocks(d: &gearscope_render::vector::Drawing) -> Vec<Block> {
    let mut out = Vec::new();
    let mut current: Option<Block> = None;
    for item in &d.items {
        match item {
            Item::BeginClip { rect_pt } => {
                current = Some(Block {
                    rect: *rect_pt,
                    ..Block::default()
                })
            }
            Item::EndClip => out.extend(current.take()),
            Item::Path {
                points,
                closed,
                fill,
                ..
            } => {
                let Some(b) = current.as_mut() else { continue };
                if *closed && fill.is_some() && !points.is_empty() {
                    let n = points.len() as f32;
                    let mean = [
                        points.iter().map(|p| p[0]).sum::<f32>() / n,
                        points.iter().map(|p| p[1]).sum::<f32>() / n,
                    ];
                    let (lo, hi) = points.iter().fold(
                        ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]),
                        |(lo, hi), p| {
                            (
                                [lo[0].min(p[0]), lo[1].min(p[1])],
                                [hi[0].max(p[0]), hi[1].max(p[1])],
                            )
                        },
                    );
                    let box_centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
                    b.marks.push(vec![mean, box_centre]);
                } else if !*closed {
                    b.lines.push(points.clone());
                }
            }
            Item::Dots { centres, .. } => {
                if let Some(b) = current.as_mut() {
                    b.marks.extend(centres.iter().map(|&c| vec![c]));
                }
            }
            _ => {}
        }
    }
    out
}

/// Distance [pt] from `q` to the polyline `line`.
fn distance_to(line: &[[f32; 2]], q: [f32; 2]) -> f32 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = dx * dx + dy * dy;
            let u = if len2 > 0.0 {
                (((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (px, py) = (a[0] + u * dx - q[0], a[1] + u * dy - q[1]);
            (px * px + py * py).sqrt()
        })
        .fold(f32::INFINITY, f32::min)
}

/// (a) Every mark in the CSV is exactly on its boundary (±b to 1e-9 of b) and between two
/// listed integration steps whose δ falls through that boundary: the crossing located
/// inside its step, not placed on the next sample.
#[test]
fn csv_marks_are_on_the_boundary_between_the_steps_that_cross_it() {
    for p in printed_of(&IMPACTS) {
        let rows = impact_rows(p);
        let mut count = 0;
        for panel in by_panel(&rows) {
            let trace: Vec<&Row> = panel
                .iter()
                .copied()
                .filter(|r| r.event == "trace")
                .collect();
            assert!(
                trace.windows(2).all(|w| w[0].t_s < w[1].t_s),
                "{}: trace rows in time order",
                p.name()
            );
            for m in marks(&panel) {
                let edge = boundary(m, &p.name());
                let at = format!(
                    "{} at {} = {}: {} at t = {:e} s",
                    p.name(),
                    p.kind.axis().map_or("", |q| q.key),
                    m.value,
                    m.event,
                    m.t_s
                );
                assert!(
                    (m.delta_m - edge).abs() <= 1e-9 * m.b,
                    "{at}: δ = {:e} m, not {edge:e} m",
                    m.delta_m
                );
                let k = trace.partition_point(|r| r.t_s < m.t_s);
                assert!(
                    k >= 1 && k < trace.len(),
                    "{at}: not between two trace rows"
                );
                let (before, after) = (trace[k - 1], trace[k]);
                assert!(
                    before.delta_m > edge && after.delta_m <= edge,
                    "{at}: the steps around it ({:e} s: {:e} m, {:e} s: {:e} m) do not cross {edge:e} m",
                    before.t_s,
                    before.delta_m,
                    after.t_s,
                    after.delta_m
                );
                count += 1;
            }
        }
        assert!(count > 0, "{}: no marks at all", p.name());
    }
}

/// (b) In the drawing, as many marks as the CSV lists in each panel, each centred on a ±b
/// line (within 0.25 pt) and on the δ(t) line (within 0.5 pt).
#[test]
fn drawn_marks_sit_on_the_b_lines_and_on_the_curve() {
    for p in printed_of(&IMPACTS) {
        let rows = impact_rows(p);
        let panels = by_panel(&rows);
        let blocks = blocks(&p.drawing);
        assert_eq!(
            blocks.len(),
            panels.len(),
            "{}: one plot area a case",
            p.name()
        );
        for (i, (block, panel)) in blocks.iter().zip(&panels).enumerate() {
            let at = format!("{} panel {}", p.name(), i + 1);
            assert_eq!(
                block.marks.len(),
                marks(panel).len(),
                "{at}: marks drawn against marks listed"
            );
            let ys = block.flat_ys();
            assert_eq!(ys.len(), 2, "{at}: the ±b lines");
            let trace = block.trace();
            for anchors in &block.marks {
                let off_line = anchors
                    .iter()
                    .flat_map(|a| ys.iter().map(move |y| (a[1] - y).abs()))
                    .fold(f32::INFINITY, f32::min);
                assert!(
                    off_line <= ON_LINE_PT,
                    "{at}: a mark at {:?} is {off_line} pt off ±b (lines at {ys:?})",
                    anchors[0]
                );
                let off_curve = anchors
                    .iter()
                    .map(|&a| distance_to(trace, a))
                    .fold(f32::INFINITY, f32::min);
                assert!(
                    off_curve <= ON_CURVE_PT,
                    "{at}: a mark at {:?} is {off_curve} pt off the δ(t) line",
                    anchors[0]
                );
            }
        }
    }
}

/// (c) The δ(t) line of every impact panel has a point in every pixel column of its plot
/// area at the figure's 300 dpi (a column is 72/300 pt).
#[test]
fn impact_lines_have_a_point_in_every_pixel_column() {
    // A point within this many pixels of a column's edge counts for both columns: the
    // drawing's points went px → pt, so a point on an edge may round to either side.
    const EDGE_PX: f32 = 1e-3;
    for p in printed_of(&IMPACTS) {
        let px_per_pt = p.print.dpi as f32 / 72.0;
        for (i, block) in blocks(&p.drawing).iter().enumerate() {
            let [left, _, right, _] = block.rect;
            let first = (left * px_per_pt).ceil() as i64;
            let last = (right * px_per_pt).floor() as i64 - 1;
            let mut hit = vec![false; (last - first + 1).max(0) as usize];
            for q in block.trace() {
                let x = q[0] * px_per_pt;
                for c in [(x - EDGE_PX).floor() as i64, (x + EDGE_PX).floor() as i64] {
                    if (first..=last).contains(&c) {
                        hit[(c - first) as usize] = true;
                    }
                }
            }
            let empty: Vec<i64> = (first..=last)
                .filter(|c| !hit[(c - first) as usize])
                .collect();
            assert!(
                empty.is_empty(),
                "{} panel {}: {} of {} pixel columns without a point, the first at column {:?}",
                p.name(),
                i + 1,
                empty.len(),
                hit.len(),
                empty.first()
            );
        }
    }
}

/// (d) A panel titled double-sided shows a back-flank hit, one titled single-sided a loss
/// of contact: in the CSV, and as marks of their shape in the scene.
#[test]
fn each_impact_panel_shows_the_class_its_title_names() {
    for p in printed_of(&IMPACTS) {
        let rows = impact_rows(p);
        let panels = by_panel(&rows);
        let plots = plots(p);
        assert_eq!(plots.len(), panels.len(), "{}", p.name());
        for (plot, panel) in plots.iter().zip(&panels) {
            // "(c) ω = 4500 rad/s: double-sided impact (paper's rule: …)": the class is the
            // first words after the value.
            let class = plot.title.split(": ").nth(1).unwrap_or("");
            let named = if class.starts_with("double-sided") {
                Some(("back-flank-hit", MarkerShape::TriangleDown))
            } else if class.starts_with("single-sided") {
                Some(("separation", MarkerShape::Circle))
            } else {
                None
            };
            let Some((event, shape)) = named else {
                continue;
            };
            assert!(
                marks(panel).iter().any(|r| r.event == event),
                "{}: `{}` lists no {event} in its window",
                p.name(),
                plot.title
            );
            assert!(
                plot.clouds
                    .iter()
                    .any(|c| c.shape == shape && !c.points.is_empty()),
                "{}: `{}` draws no {shape:?} mark",
                p.name(),
                plot.title
            );
        }
    }
}

/// Time axes are relative: the impact panels and the validation's δ(t) panels start at
/// x = 0 (t = t₀, stated in the sidecar), with t₀ in the axis label.
#[test]
fn time_axes_start_at_their_origin() {
    let kinds: Vec<FigureKind> = IMPACTS
        .iter()
        .copied()
        .chain([FigureKind::Validation])
        .collect();
    for p in printed_of(&kinds) {
        let timed: Vec<&Plot2d> = plots(p)
            .into_iter()
            .filter(|plot| p.kind != FigureKind::Validation || plot.title.contains("δ(t)"))
            .collect();
        assert!(!timed.is_empty(), "{}: no δ(t) panel", p.name());
        for plot in timed {
            // At t₀ to rounding (the first step lands within 1e-12 s of the asked start).
            assert!(
                plot.x_range[0].abs() < 1e-6,
                "{}: `{}` starts at {}",
                p.name(),
                plot.title,
                plot.x_range[0]
            );
            assert!(plot.x_range[1] > 0.0, "{}: `{}`", p.name(), plot.title);
            assert!(
                plot.x_label.contains("t₀"),
                "{}: x label `{}`",
                p.name(),
                plot.x_label
            );
        }
    }
}

/// The impact panels draw the analysed trajectory: re-integrated at every step from a
/// recorded state, they agree with the recorded samples to 1/1000 of b.
#[test]
fn impact_windows_retrace_the_analysed_run() {
    for p in printed_of(&IMPACTS) {
        let rows = impact_rows(p);
        let cases = p.figure.facts["cases"]
            .as_array()
            .unwrap_or_else(|| panic!("{}: cases in the facts", p.name()));
        let panels = by_panel(&rows);
        assert_eq!(cases.len(), panels.len(), "{}", p.name());
        for (case, panel) in cases.iter().zip(&panels) {
            let deviation = case["reintegration_max_deviation_m"]
                .as_f64()
                .unwrap_or(f64::INFINITY);
            assert!(
                deviation <= 1e-3 * panel[0].b,
                "{} at {}: {deviation:e} m off the recorded samples",
                p.name(),
                panel[0].value
            );
        }
    }
}

/// The phase figure's Poincaré points are the states at whole driving-gear revolutions.
#[test]
fn poincare_points_are_states_at_the_section() {
    for p in printed_of(&[FigureKind::Phase]) {
        let omega = p.figure.facts["omega"].as_f64().expect("ω in the facts");
        let mut lines = p.figure.csv.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        let flag = header.iter().position(|h| *h == "poincare").expect("flag");
        let mut n = 0;
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), header.len(), "{}: `{line}`", p.name());
            if f[flag] == "1" {
                let t: f64 = f[0].parse().expect("t");
                let revs = t * omega / std::f64::consts::TAU;
                assert!(
                    (revs - revs.round()).abs() < 1e-6,
                    "{}: Poincaré point at {t:e} s is {revs} revolutions",
                    p.name()
                );
                n += 1;
            }
        }
        assert!(n >= 2, "{}: {n} Poincaré points", p.name());
    }
}
