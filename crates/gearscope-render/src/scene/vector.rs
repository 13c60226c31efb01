//! A scene as a vector [`Drawing`]: the GPU pass's geometry, computed the same way
//! (`panel_geometry`, `cell_runs`, `axes_lines`, the surface's mesh and shading, the gears'
//! marks), then the overlay's egui shapes on top, as the GPU paints them.
//!
//! Lines are reduced per pixel column of the PNG at the same size (M4, as the line
//! renderer does), which keeps every visible extreme. The 3-D waterfall is its mesh's quads,
//! each shaded as the shader shades its corners, drawn back to front with the 3-D lines cut
//! into short pieces sorted among them (the painter's algorithm), so hidden parts stay
//! hidden without a depth buffer.

use glam::Vec3;

use super::text::scene_overlay_shapes;
use super::*;
use crate::surface::{shade, SurfaceMesh};
use crate::vector::{push_egui_shapes, Drawing, Item, Stroke};

/// The vector drawing of `scene` laid out at `size` [px] with `typo`, in points.
pub fn scene_drawing(scene: &Scene, size: [u32; 2], typo: &Typography) -> Drawing {
    // One SI prefix per quantity across the figure (idempotent).
    let typo = &typo.for_scene(scene);
    let ppp = typo.pixels_per_point;
    let mut d = Drawing {
        title: scene.title.clone(),
        size_pt: [size[0] as f32 / ppp, size[1] as f32 / ppp],
        items: Vec::new(),
    };
    let rects = panel_rects(scene, size, typo);
    let key_room = scene_key_room_pt(scene, &rects, typo);
    for (panel, rect) in scene.panels.iter().zip(rects) {
        let geometry = panel_geometry(rect, size, typo, &panel.kind, key_room);
        let mut out = Out {
            ppp,
            items: &mut d.items,
        };
        match (&panel.kind, &geometry) {
            (
                PanelKind::Plot(p),
                Prepared::Plot {
                    view,
                    bar,
                    key_room_pt,
                    ..
                },
            ) => plot(&mut out, p, view, *bar, rect, typo, *key_room_pt),
            (PanelKind::Waterfall(wf), Prepared::Waterfall(w)) => waterfall(&mut out, wf, w, typo),
            (PanelKind::Gears(gv), Prepared::Gears { view, .. }) => {
                gears(&mut out, gv, view, rect, typo)
            }
            _ => {}
        }
    }
    push_egui_shapes(&scene_overlay_shapes(scene, size, typo), &mut d.items);
    d
}

/// Items in points from pixel geometry.
struct Out<'a> {
    ppp: f32,
    items: &'a mut Vec<Item>,
}

impl Out<'_> {
    fn pt(&self, p: [f32; 2]) -> [f32; 2] {
        [p[0] / self.ppp, p[1] / self.ppp]
    }

    fn rect(&mut self, r: PixelRect, fill: Rgba) {
        if r.width_px > 0.0 && r.height_px > 0.0 && fill[3] > 0.0 {
            let s = 1.0 / self.ppp;
            self.items.push(Item::Rect {
                rect_pt: [r.x_px * s, r.y_px * s, r.right_px() * s, r.bottom_px() * s],
                fill,
            });
        }
    }

    fn line(&mut self, points_px: &[[f32; 2]], color: Rgba, width_px: f32) {
        if points_px.len() >= 2 && color[3] > 0.0 && width_px > 0.0 {
            let points = points_px.iter().map(|&p| self.pt(p)).collect();
            self.items.push(Item::Path {
                points,
                closed: false,
                fill: None,
                stroke: Some(Stroke {
                    color,
                    width_pt: width_px / self.ppp,
                }),
            });
        }
    }

    fn pixel_lines(&mut self, lines: &[crate::PixelPolyline]) {
        for l in lines {
            self.line(&l.points_px, l.color, l.width_px);
        }
    }

    fn clip(&mut self, r: PixelRect) {
        let s = 1.0 / self.ppp;
        self.items.push(Item::BeginClip {
            rect_pt: [r.x_px * s, r.y_px * s, r.right_px() * s, r.bottom_px() * s],
        });
    }

    /// A data polyline through `view`, reduced per pixel column, broken at non-finite
    /// points.
    fn data_line(&mut self, view: &PlotView, points: &[[f32; 2]], color: Rgba, width_px: f32) {
        let px: Vec<[f32; 2]> = points
            .iter()
            .map(|p| {
                if p[0].is_finite() && p[1].is_finite() {
                    view.data_to_px(f64::from(p[0]), f64::from(p[1]))
                } else {
                    [f32::NAN, f32::NAN]
                }
            })
            .collect();
        let mut runs: Vec<Vec<[f32; 2]>> = Vec::new();
        crate::lines::decimate(
            &px,
            |x| x.floor(),
            |a, b| match runs.last_mut() {
                Some(run) if run.last() == Some(&a) => run.push(b),
                _ => runs.push(vec![a, b]),
            },
        );
        for run in runs {
            self.line(&run, color, width_px);
        }
    }
}

fn plot(
    out: &mut Out<'_>,
    p: &Plot2d,
    view: &PlotView,
    bar: Option<PixelRect>,
    panel: PixelRect,
    typo: &Typography,
    key_room_pt: f32,
) {
    let ppp = typo.pixels_per_point;
    let mark = ppp * typo.mark_scale;
    let vr = view.viewport.rect();
    let spec = plot_spec(p, typo, panel, key_room_pt);
    let al = axes_lines(view, &spec, ppp);
    // Under the data: bands, cells, the colour bar, markers (as the GPU's `bands`).
    for b in &p.bands {
        let ya = view.data_to_px(p.x_range[0], b.y0)[1].clamp(vr.y_px, vr.bottom_px());
        let yb = view.data_to_px(p.x_range[0], b.y1)[1].clamp(vr.y_px, vr.bottom_px());
        let r = PixelRect::new(vr.x_px, ya.min(yb), vr.width_px, (ya - yb).abs());
        out.rect(r, b.color);
    }
    if let Some(grid) = &p.cells {
        for (r, c) in cell_runs(view, vr, grid) {
            out.rect(r, c);
        }
    }
    if let (Some(b), Some(cb)) = (bar, &p.colour_bar) {
        colour_bar(out, &b, cb);
    }
    for m in &p.markers {
        let x = view.data_to_px(m.x, p.y_range[0])[0];
        if x >= vr.x_px && x <= vr.right_px() {
            out.line(&[[x, vr.y_px], [x, vr.bottom_px()]], m.color, mark);
        }
    }
    out.pixel_lines(&al.grid);
    out.clip(vr);
    for l in &p.lines {
        out.data_line(view, &l.points, l.color, l.width_px * mark);
    }
    for c in &p.clouds {
        let centres: Vec<[f32; 2]> = c
            .points
            .iter()
            .filter(|q| q[0].is_finite() && q[1].is_finite())
            .map(|q| out.pt(view.data_to_px(f64::from(q[0]), f64::from(q[1]))))
            .collect();
        if !centres.is_empty() {
            out.items.push(Item::Dots {
                centres,
                diameter_pt: c.diameter_px * mark / ppp,
                color: c.color,
                shape: c.shape,
            });
        }
    }
    out.items.push(Item::EndClip);
    out.pixel_lines(&al.frame);
}

/// The colour bar as one rectangle per stop, low end at the bottom.
fn colour_bar(out: &mut Out<'_>, bar: &PixelRect, cb: &ColourBar) {
    let n = cb.stops.len();
    for (i, &c) in cb.stops.iter().enumerate() {
        let h = bar.height_px / n as f32;
        // A hair of overlap so no background shows between stops.
        let y = bar.bottom_px() - (i + 1) as f32 * h;
        out.rect(
            PixelRect::new(bar.x_px, y - 0.02 * h, bar.width_px, 1.04 * h),
            c,
        );
    }
}

/// Frequency columns of the vector surface at most (max-pooled, so no peak is lost): a
/// column is then about half a millimetre of a two-column figure, and the file stays small.
const VECTOR_SURFACE_COLUMNS: usize = 240;
/// Parameter rows of the vector surface at most (max-pooled, as the columns).
const VECTOR_SURFACE_ROWS: usize = 120;

/// A piece of the waterfall to paint, by its distance from the eye.
enum Piece {
    Quad([[f32; 2]; 4], Rgba),
    Segment([[f32; 2]; 2], Rgba, f32),
}

fn waterfall(out: &mut Out<'_>, wf: &Waterfall3d, w: &WaterfallPanel, typo: &Typography) {
    let (viewport, camera) = (&w.viewport, &w.camera);
    let mark = typo.pixels_per_point * typo.mark_scale;
    if let (Some(b), Some(cb)) = (w.bar, &wf.colour_bar) {
        colour_bar(out, &b, cb);
    }
    let grid = SurfaceGrid {
        n_params: wf.n_params,
        n_freqs: wf.n_freqs,
        heights: &wf.heights,
    };
    let Ok(mesh) = SurfaceMesh::build(&grid, VECTOR_SURFACE_COLUMNS, VECTOR_SURFACE_ROWS) else {
        return;
    };
    // Depth order in display space (the box as drawn, stretched); shading in the box's own
    // coordinates, as the shader shades.
    let (eye, eye_in_box) = (camera.eye(), camera.eye_in_box());
    let depth_of = |p: Vec3| camera.display_point(p).distance(eye);
    let view_proj = camera.view_proj(viewport.aspect());
    let r = viewport.rect();
    let project = |p: Vec3| -> Option<[f32; 2]> {
        let clip = view_proj * p.extend(1.0);
        (clip.w > 1e-6).then(|| {
            let n = clip.truncate() / clip.w;
            [
                r.x_px + (n.x * 0.5 + 0.5) * r.width_px,
                r.y_px + (0.5 - n.y * 0.5) * r.height_px,
            ]
        })
    };
    let (np, nc) = (mesh.n_params, mesh.n_cols);
    let pos = |i: usize, j: usize| Vec3::from(mesh.positions[i * nc + j]);
    let colour =
        |i: usize, j: usize| shade(pos(i, j), Vec3::from(mesh.normals[i * nc + j]), eye_in_box);
    let mut pieces: Vec<(f32, Piece)> = Vec::with_capacity(np * nc * 2);
    for i in 0..np.saturating_sub(1) {
        for j in 0..nc.saturating_sub(1) {
            let corners = [pos(i, j), pos(i, j + 1), pos(i + 1, j + 1), pos(i + 1, j)];
            let Some(px) = corners
                .iter()
                .map(|&c| project(c))
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            let cs = [
                colour(i, j),
                colour(i, j + 1),
                colour(i + 1, j + 1),
                colour(i + 1, j),
            ];
            let mean = |k: usize| cs.iter().map(|c| c[k]).sum::<f32>() / 4.0;
            let centre = corners.iter().copied().sum::<Vec3>() / 4.0;
            pieces.push((
                depth_of(centre),
                Piece::Quad(
                    [px[0], px[1], px[2], px[3]],
                    [mean(0), mean(1), mean(2), 1.0],
                ),
            ));
        }
    }
    // The 3-D lines as the GPU draws them (frame, slices, order lines), cut into pieces of at
    // most 1/100 of the box across. Those on the surface or the floor are pulled a little
    // towards the eye, as the GPU's depth bias does, so that they are painted after the
    // surface they lie on; those on the walls are pushed away from it, so that the spectra in
    // front always cover them. Each piece is opaque, its colour blended over what lies under
    // it (the surface under a slice, else white): a PDF holds one graphics state per
    // translucent path, which would swell the file.
    const BIAS: f32 = 0.006;
    let mut segment = |a: Vec3, b: Vec3, color: Rgba, width: f32, bias: f32| {
        if !(a.is_finite() && b.is_finite()) {
            return;
        }
        // Depth order needs short pieces across the box; up and down (a slice's steep
        // flank) the depth changes little.
        let d = b - a;
        let n = (((d.x * d.x + d.z * d.z).sqrt() / 0.01).ceil() as usize).max(1);
        for k in 0..n {
            let p0 = a.lerp(b, k as f32 / n as f32);
            let p1 = a.lerp(b, (k + 1) as f32 / n as f32);
            if let (Some(q0), Some(q1)) = (project(p0), project(p1)) {
                let depth = depth_of(0.5 * (p0 + p1)) + bias;
                pieces.push((depth, Piece::Segment([q0, q1], color, width)));
            }
        }
    };
    let over = |c: Rgba, under: Rgba| -> Rgba {
        let mix = |k: usize| c[k] * c[3] + under[k] * (1.0 - c[3]);
        [mix(0), mix(1), mix(2), 1.0]
    };
    for l in waterfall_frame_lines(wf, w, typo) {
        let bias = if l.on_floor { -BIAS } else { BIAS };
        segment(
            l.ends[0].into(),
            l.ends[1].into(),
            over(l.color, WHITE),
            l.width_pt * mark,
            bias,
        );
    }
    let step = slice_step(np, viewport, typo);
    for i in (0..np).filter(|i| i % step == 0 || i + 1 == np) {
        for j in 0..nc.saturating_sub(1) {
            let under = [0, 1, 2, 3].map(|k| 0.5 * (colour(i, j)[k] + colour(i, j + 1)[k]));
            segment(
                pos(i, j),
                pos(i, j + 1),
                over(SLICE_COLOR, under),
                mark,
                -BIAS,
            );
        }
    }
    for (pts, _, c) in &wf.order_lines {
        for w in pts.windows(2) {
            // On the floor like the frame's floor edges; elsewhere (a leader above the box)
            // behind whatever it meets.
            let on_floor = w[0][1].abs() < 1e-4 && w[1][1].abs() < 1e-4;
            segment(
                w[0].into(),
                w[1].into(),
                over(*c, WHITE),
                ORDER_LINE_PT * mark,
                if on_floor { -BIAS } else { BIAS },
            );
        }
    }
    pieces.sort_by(|a, b| b.0.total_cmp(&a.0));
    out.clip(r);
    for (_, piece) in pieces {
        match piece {
            Piece::Quad(px, c) => {
                // Grown by a quarter pixel about its centre: abutting polygons would show
                // hairline seams in anti-aliasing viewers.
                let cx = px.iter().map(|p| p[0]).sum::<f32>() / 4.0;
                let cy = px.iter().map(|p| p[1]).sum::<f32>() / 4.0;
                let grown = px.map(|p| {
                    let (dx, dy) = (p[0] - cx, p[1] - cy);
                    let len = (dx * dx + dy * dy).sqrt().max(1e-6);
                    out.pt([p[0] + 0.25 * dx / len, p[1] + 0.25 * dy / len])
                });
                out.items.push(Item::Path {
                    points: grown.to_vec(),
                    closed: true,
                    fill: Some(c),
                    stroke: None,
                });
            }
            Piece::Segment(px, c, w) => out.line(&px, c, w),
        }
    }
    out.items.push(Item::EndClip);
}

fn gears(out: &mut Out<'_>, gv: &GearsView, view: &PlotView, panel: PixelRect, typo: &Typography) {
    let ppp = typo.pixels_per_point;
    let pair = &gv.pair;
    if pair.gear1().validate().is_err() || pair.gear2().validate().is_err() {
        return;
    }
    let x_span = (view.x_range[1] - view.x_range[0])
        .abs()
        .max(f64::MIN_POSITIVE);
    let px_per_m = f64::from(view.viewport.width_px) / x_span;
    let samples = crate::gears::samples_per_flank(pair, px_per_m);
    let gears = [pair.gear1(), pair.gear2()];
    let outlines = [gears[0].outline_m(samples), gears[1].outline_m(samples)];
    let (centres, rotations) = crate::gears::placement(pair, &gv.pose);
    let to_px = |pts: Vec<[f32; 2]>| -> Vec<[f32; 2]> {
        pts.iter()
            .map(|p| view.data_to_px(f64::from(p[0]), f64::from(p[1])))
            .collect()
    };
    out.clip(view.viewport.rect());
    for (g, colour) in [gv.style.gear1, gv.style.gear2].into_iter().enumerate() {
        let outline = to_px(crate::gears::place(&outlines[g], &centres, &rotations, g));
        let bore = crate::gears::circle_m(gears[g].bore_radius_m(), px_per_m);
        let bore = to_px(crate::gears::place(&bore, &centres, &rotations, g));
        out.items.push(Item::Region {
            rings: vec![
                outline.iter().map(|&p| out.pt(p)).collect(),
                bore.iter().map(|&p| out.pt(p)).collect(),
            ],
            fill: colour,
        });
    }
    let (lines, contacts, pitch) =
        crate::gears::gear_marks(pair, &gv.pose, &gv.style, px_per_m, &outlines);
    for (pts, c, w) in lines {
        out.data_line(view, &pts, c, w);
    }
    for (pts, c, diameter_px) in [
        (contacts, gv.style.contact, 8.0),
        (pitch.to_vec(), gv.style.outline, 4.0),
    ] {
        let centres: Vec<[f32; 2]> = pts
            .iter()
            .map(|p| out.pt(view.data_to_px(f64::from(p[0]), f64::from(p[1]))))
            .collect();
        if !centres.is_empty() {
            out.items.push(Item::Dots {
                centres,
                diameter_pt: diameter_px / ppp,
                color: c,
                shape: MarkerShape::Circle,
            });
        }
    }
    out.items.push(Item::EndClip);
    let spec = AxesSpec {
        style: AxesStyle {
            grid: None,
            ..typo.axes_style()
        },
        ..axes_spec(&gv.title, "x [m]", "y [m]", false, typo, panel)
    };
    out.pixel_lines(&axes_lines(view, &spec, ppp).frame);
}
