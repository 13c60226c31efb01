//! Vector output: a figure as a flat list of drawing items in points (1/72 inch, y down),
//! written as SVG ([`to_svg`]) and converted to PDF ([`svg_to_pdf`]).
//!
//! The items come from the same places as the GPU's pixels: the data geometry from the
//! scene's panels (`scene::vector`) and all text and decorations from the very egui frame
//! the GPU overlay paints ([`push_egui_shapes`]), so the three formats share one layout.
//! Text stays text: each run of glyphs of one colour and size becomes one `<text>` with
//! the width egui measured (`textLength`), so a viewer's substitute font keeps the layout.

mod pdf;
mod svg;

pub use pdf::svg_to_pdf;
pub use svg::to_svg;

use crate::scene::MarkerShape;
use crate::Rgba;

/// A stroke: colour and width [pt].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    pub color: Rgba,
    pub width_pt: f32,
}

/// One run of text on one baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct TextRun {
    pub text: String,
    /// Start of the baseline [pt], in the frame of `rotation` when there is one.
    pub x_pt: f32,
    pub y_pt: f32,
    pub size_pt: f32,
    pub color: Rgba,
    /// Advance width of the run as laid out [pt].
    pub width_pt: f32,
    /// Rotation about a point [pt], radians clockwise on the page (egui's sense).
    pub rotation: Option<([f32; 2], f32)>,
    /// Set in the bold face (a panel letter), else the regular one.
    pub bold: bool,
}

/// A drawing item. Coordinates in points, origin top-left, y down.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// A polyline or polygon; `fill` applies to closed paths.
    Path {
        points: Vec<[f32; 2]>,
        closed: bool,
        fill: Option<Rgba>,
        stroke: Option<Stroke>,
    },
    /// Closed rings filled by the even-odd rule (a gear body with its bore).
    Region {
        rings: Vec<Vec<[f32; 2]>>,
        fill: Rgba,
    },
    /// An axis-aligned filled rectangle: left, top, right, bottom.
    Rect {
        rect_pt: [f32; 4],
        fill: Rgba,
    },
    /// Marks of one shape, size and colour (a point cloud): discs of `diameter_pt`, or the
    /// polygons of the same area ([`marker_polygon`]).
    Dots {
        centres: Vec<[f32; 2]>,
        diameter_pt: f32,
        color: Rgba,
        shape: MarkerShape,
    },
    Text(TextRun),
    /// Items up to the matching [`Item::EndClip`] are clipped to this rectangle.
    BeginClip {
        rect_pt: [f32; 4],
    },
    EndClip,
}

/// A figure's vector drawing: its page size and items, painted in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    pub title: String,
    pub size_pt: [f32; 2],
    pub items: Vec<Item>,
}

impl Drawing {
    /// Every text run's text, in paint order.
    pub fn texts(&self) -> impl Iterator<Item = &TextRun> {
        self.items.iter().filter_map(|i| match i {
            Item::Text(t) => Some(t),
            _ => None,
        })
    }
}

/// Sizes of the polygon marks relative to the radius r of the disc of equal area (the GPU's
/// marks, `shaders/marker_shape.wgsl`, use the same): the square's half side sqrt(π)/2, the
/// diamond's half diagonal sqrt(π/2), the equilateral triangle's inradius sqrt(π/(3√3))
/// (its apex twice that from the centre).
const SQUARE_HALF: f32 = 0.886_226_9;
const DIAMOND_HALF: f32 = 1.253_314_1;
const TRIANGLE_INRADIUS: f32 = 0.777_560_2;

/// The outline of a mark of `shape` centred at `centre` [pt, y down] with the area of a disc
/// of `diameter`: its corners in order, or None for a disc.
pub fn marker_polygon(
    shape: MarkerShape,
    centre: [f32; 2],
    diameter: f32,
) -> Option<Vec<[f32; 2]>> {
    let r = 0.5 * diameter;
    let [x, y] = centre;
    let corners = |offsets: &[[f32; 2]]| {
        offsets
            .iter()
            .map(|[dx, dy]| [x + dx * r, y + dy * r])
            .collect::<Vec<_>>()
    };
    let (h, d, i) = (SQUARE_HALF, DIAMOND_HALF, TRIANGLE_INRADIUS);
    // The triangle's half side: inradius · √3.
    let t = i * 3f32.sqrt();
    match shape {
        MarkerShape::Circle => None,
        MarkerShape::Square => Some(corners(&[[-h, -h], [h, -h], [h, h], [-h, h]])),
        // y down: "up" is towards smaller y.
        MarkerShape::TriangleUp => Some(corners(&[[0.0, -2.0 * i], [t, i], [-t, i]])),
        MarkerShape::TriangleDown => Some(corners(&[[0.0, 2.0 * i], [-t, -i], [t, -i]])),
        MarkerShape::Diamond => Some(corners(&[[0.0, -d], [d, 0.0], [0.0, d], [-d, 0.0]])),
    }
}

/// egui's straight-alpha colour of a premultiplied `Color32`.
fn rgba_of(c: egui::Color32) -> Rgba {
    let [r, g, b, a] = c.to_srgba_unmultiplied();
    [r, g, b, a].map(|v| f32::from(v) / 255.0)
}

/// Appends the painted shapes of an egui frame (coordinates in egui points, which are the
/// drawing's points) as items: rectangles, segments, paths, circles and text.
pub fn push_egui_shapes(shapes: &[egui::epaint::ClippedShape], items: &mut Vec<Item>) {
    for clipped in shapes {
        push_shape(&clipped.shape, items);
    }
}

fn push_shape(shape: &egui::Shape, items: &mut Vec<Item>) {
    use egui::Shape;
    let stroke = |s: egui::Stroke| {
        (s.width > 0.0 && s.color.a() > 0).then(|| Stroke {
            color: rgba_of(s.color),
            width_pt: s.width,
        })
    };
    match shape {
        Shape::Vec(v) => v.iter().for_each(|s| push_shape(s, items)),
        Shape::Rect(r) => {
            let rect_pt = [r.rect.min.x, r.rect.min.y, r.rect.max.x, r.rect.max.y];
            if r.fill.a() > 0 {
                items.push(Item::Rect {
                    rect_pt,
                    fill: rgba_of(r.fill),
                });
            }
            if let Some(s) = stroke(r.stroke) {
                let [l, t, rr, b] = rect_pt;
                items.push(Item::Path {
                    points: vec![[l, t], [rr, t], [rr, b], [l, b]],
                    closed: true,
                    fill: None,
                    stroke: Some(s),
                });
            }
        }
        Shape::LineSegment { points, stroke: s } => {
            if let Some(s) = stroke(*s) {
                items.push(Item::Path {
                    points: points.iter().map(|p| [p.x, p.y]).collect(),
                    closed: false,
                    fill: None,
                    stroke: Some(s),
                });
            }
        }
        Shape::Path(p) => {
            let color = match p.stroke.color {
                egui::epaint::ColorMode::Solid(c) => c,
                _ => egui::Color32::TRANSPARENT,
            };
            items.push(Item::Path {
                points: p.points.iter().map(|p| [p.x, p.y]).collect(),
                closed: p.closed,
                fill: (p.closed && p.fill.a() > 0).then(|| rgba_of(p.fill)),
                stroke: stroke(egui::Stroke::new(p.stroke.width, color)),
            });
        }
        Shape::Circle(c) if c.fill.a() > 0 => items.push(Item::Dots {
            centres: vec![[c.center.x, c.center.y]],
            diameter_pt: 2.0 * c.radius,
            color: rgba_of(c.fill),
            shape: MarkerShape::Circle,
        }),
        Shape::Text(t) => push_text(t, items),
        _ => {}
    }
}

/// A galley as runs: per row, consecutive glyphs of one colour, size and weight.
fn push_text(t: &egui::epaint::TextShape, items: &mut Vec<Item>) {
    let galley = &t.galley;
    // Glyph → font size and weight through the layout job's sections (in character order,
    // newlines having no glyph); one size, regular, for all when the counts disagree.
    let job = &galley.job;
    let bold_family = crate::scene::bold_family();
    let mut sizes: Vec<(f32, bool)> = Vec::new();
    for (i, ch) in job.text.char_indices() {
        if ch == '\n' {
            continue;
        }
        let style = job
            .sections
            .iter()
            .find(|s| (s.byte_range.start.0..s.byte_range.end.0).contains(&i))
            .map_or((0.0, false), |s| {
                (
                    s.format.font_id.size,
                    s.format.font_id.family == bold_family,
                )
            });
        sizes.push(style);
    }
    let n_glyphs: usize = galley.rows.iter().map(|r| r.row.glyphs.len()).sum();
    let uniform = job
        .sections
        .iter()
        .map(|s| s.format.font_id.size)
        .fold(0.0, f32::max);
    if sizes.len() != n_glyphs {
        sizes = vec![(uniform, false); n_glyphs];
    }
    let rotation = (t.angle != 0.0).then_some(([t.pos.x, t.pos.y], t.angle));
    let origin = if rotation.is_some() {
        egui::Pos2::ZERO
    } else {
        t.pos
    };
    let mut k = 0;
    for placed in &galley.rows {
        let row = &placed.row;
        let mut run: Option<TextRun> = None;
        let flush = |run: &mut Option<TextRun>, items: &mut Vec<Item>| {
            if let Some(mut r) = run.take() {
                let trimmed = r.text.trim_end();
                if !trimmed.is_empty() {
                    r.text = trimmed.to_string();
                    items.push(Item::Text(r));
                }
            }
        };
        for g in &row.glyphs {
            let (size, bold) = sizes.get(k).copied().unwrap_or((uniform, false));
            k += 1;
            let color = t.override_text_color.map(rgba_of).unwrap_or_else(|| {
                let c = row
                    .visuals
                    .mesh
                    .vertices
                    .get(g.first_vertex as usize)
                    .map_or(t.fallback_color, |v| v.color);
                rgba_of(if c == egui::Color32::PLACEHOLDER {
                    t.fallback_color
                } else {
                    c
                })
            });
            let x = origin.x + placed.pos.x + g.pos.x;
            let y = origin.y + placed.pos.y + g.pos.y;
            let whitespace = g.chr.is_whitespace();
            match run.as_mut() {
                // Spaces join the run they are in (their colour is not painted).
                Some(r)
                    if r.size_pt == size && r.bold == bold && (whitespace || r.color == color) =>
                {
                    r.text.push(g.chr);
                    if !whitespace {
                        r.width_pt = x + g.advance_width - r.x_pt;
                    }
                }
                _ => {
                    flush(&mut run, items);
                    if whitespace {
                        continue;
                    }
                    run = Some(TextRun {
                        text: g.chr.to_string(),
                        x_pt: x,
                        y_pt: y,
                        size_pt: size,
                        color,
                        width_pt: g.advance_width,
                        rotation,
                        bold,
                    });
                }
            }
        }
        flush(&mut run, items);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shoelace area of a polygon.
    fn area(p: &[[f32; 2]]) -> f32 {
        let n = p.len();
        0.5 * (0..n)
            .map(|k| {
                let (a, b) = (p[k], p[(k + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f32>()
            .abs()
    }

    /// Every polygon mark has the disc's area (no class looks heavier) and its centroid at
    /// the centre; the triangles point the way they are named (y down).
    #[test]
    fn marks_have_the_area_of_their_disc_and_point_their_way() {
        let (centre, diameter) = ([10.0, 20.0], 4.0);
        let disc = std::f32::consts::PI * 4.0;
        for shape in [
            MarkerShape::Square,
            MarkerShape::TriangleUp,
            MarkerShape::TriangleDown,
            MarkerShape::Diamond,
        ] {
            let p = marker_polygon(shape, centre, diameter).expect("a polygon");
            assert!(
                (area(&p) - disc).abs() < 1e-3 * disc,
                "{shape:?}: {}",
                area(&p)
            );
            let n = p.len() as f32;
            let cx = p.iter().map(|q| q[0]).sum::<f32>() / n;
            let cy = p.iter().map(|q| q[1]).sum::<f32>() / n;
            assert!(
                (cx - 10.0).abs() < 1e-4 && (cy - 20.0).abs() < 1e-4,
                "{shape:?}"
            );
        }
        let top = |s| {
            marker_polygon(s, centre, diameter)
                .expect("a polygon")
                .iter()
                .map(|q| q[1])
                .fold(f32::INFINITY, f32::min)
        };
        // The up triangle's apex is above (smaller y) the down triangle's top edge.
        assert!(top(MarkerShape::TriangleUp) < top(MarkerShape::TriangleDown));
        assert!(marker_polygon(MarkerShape::Circle, centre, diameter).is_none());
    }

    #[test]
    fn trailing_spaces_do_not_widen_a_run() {
        let ctx = egui::Context::default();
        let mut items = Vec::new();
        let mut out = ctx.run_ui(Default::default(), |ui| {
            ui.painter().text(
                egui::Pos2::new(10.0, 20.0),
                egui::Align2::LEFT_TOP,
                "ab  ",
                egui::FontId::proportional(10.0),
                egui::Color32::BLACK,
            );
        });
        push_egui_shapes(&out.shapes, &mut items);
        // Nothing is painted: the font atlas's updates are dropped on purpose.
        out.textures_delta.clear();
        let runs: Vec<_> = items
            .iter()
            .filter_map(|i| match i {
                Item::Text(t) => Some(t.clone()),
                _ => None,
            })
            .collect();
        assert_eq!(runs.len(), 1, "{runs:?}");
        assert_eq!(runs[0].text, "ab");
        assert!(runs[0].x_pt >= 10.0 && runs[0].y_pt > 20.0, "{:?}", runs[0]);
        assert_eq!(runs[0].size_pt, 10.0);
    }
}
