//! Spur-gear pair drawing with true involute teeth.
//!
//! Frame (metres, y up): gear 1 centred at the origin, gear 2 at (a, 0) with the centre
//! distance a = (z1 + z2) m / 2, both plus the caller's centre offsets. φ1 turns gear 1
//! counter-clockwise, φ2 turns gear 2 clockwise, so φ2 = φ1 z1/z2 is rigid meshing (the
//! model's θ1, θ2 convention). At φ1 = φ2 = 0 a tooth of gear 1 points at gear 2 along +x and
//! gear 2 is turned by half a tooth pitch, so the teeth interleave.

use std::f64::consts::{PI, TAU};

use super::gpu_buffer::{GrowBuffer, UniformBlock};
use super::lines::{LineRenderer, Polyline};
use super::pipeline::{self, PipelineSpec};
use super::points::{PointCloud, PointColors, PointRenderer};
use super::{pack_rgba, PassFormat, PlotUniform, PlotView, RenderError, Rgba, Viewport};

/// A standard (unshifted) spur gear: addendum m, dedendum 1.25 m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearGeometry {
    pub teeth: u32,
    pub module_m: f64,
    pub pressure_angle_rad: f64,
}

fn involute_fn(a: f64) -> f64 {
    a.tan() - a
}

impl GearGeometry {
    pub fn pitch_radius_m(&self) -> f64 {
        0.5 * self.module_m * f64::from(self.teeth)
    }

    pub fn base_radius_m(&self) -> f64 {
        self.pitch_radius_m() * self.pressure_angle_rad.cos()
    }

    pub fn tip_radius_m(&self) -> f64 {
        self.pitch_radius_m() + self.module_m
    }

    pub fn root_radius_m(&self) -> f64 {
        self.pitch_radius_m() - 1.25 * self.module_m
    }

    /// Radius of the drawn bore (a visual hub hole, not part of the tooth geometry).
    pub fn bore_radius_m(&self) -> f64 {
        0.25 * self.root_radius_m()
    }

    /// Half the angular tooth thickness at radius `r_m` ≥ base radius: π/(2z) + inv α − inv α_r.
    pub fn half_thickness_rad(&self, r_m: f64) -> f64 {
        let rb = self.base_radius_m();
        let alpha_r = (rb / r_m.max(rb)).clamp(-1.0, 1.0).acos();
        PI / (2.0 * f64::from(self.teeth)) + involute_fn(self.pressure_angle_rad)
            - involute_fn(alpha_r)
    }

    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |why: String| Err(RenderError::InvalidInput(format!("gear {self:?}: {why}")));
        if self.teeth < 6 {
            return bad("needs at least 6 teeth".into());
        }
        if !(self.module_m > 0.0 && self.module_m.is_finite()) {
            return bad("module must be positive".into());
        }
        if !(self.pressure_angle_rad > 0.0 && self.pressure_angle_rad < 0.6) {
            return bad("pressure angle must be in (0°, 34°)".into());
        }
        if self.root_radius_m() <= 0.0 {
            return bad("root circle radius is not positive".into());
        }
        if self.half_thickness_rad(self.tip_radius_m()) <= 0.0 {
            return bad("teeth are pointed below the tip circle".into());
        }
        Ok(())
    }

    /// Closed outline in the gear frame (tooth 0 centred on +x), counter-clockwise with
    /// non-decreasing polar angle (star-shaped about the centre). Each flank has
    /// `samples_per_flank` points spaced evenly in roll angle.
    pub fn outline_m(&self, samples_per_flank: usize) -> Vec<[f64; 2]> {
        let n = samples_per_flank.max(2);
        let z = self.teeth as usize;
        let (rb, ra, rf) = (
            self.base_radius_m(),
            self.tip_radius_m(),
            self.root_radius_m(),
        );
        // The involute starts at the base circle or, when the root circle lies above it,
        // at the root circle; below the base circle the flank is radial.
        let r_start = rf.max(rb);
        let roll = |r: f64| ((r / rb).powi(2) - 1.0).max(0.0).sqrt();
        let (t0, t1) = (roll(r_start), roll(ra));
        let flank_r: Vec<f64> = (0..n)
            .map(|i| rb * (1.0 + (t0 + (t1 - t0) * i as f64 / (n - 1) as f64).powi(2)).sqrt())
            .collect();
        let beta_start = self.half_thickness_rad(r_start);
        let beta_tip = self.half_thickness_rad(ra);
        let pitch = TAU / z as f64;
        let polar = |r: f64, ang: f64| [r * ang.cos(), r * ang.sin()];
        let tip_samples = 4;
        let root_samples = 6;

        let mut pts = Vec::with_capacity(z * (2 * n + tip_samples + root_samples + 2));
        for k in 0..z {
            let c = k as f64 * pitch;
            if rf < rb {
                pts.push(polar(rf, c - beta_start));
            }
            pts.extend(
                flank_r
                    .iter()
                    .map(|&r| polar(r, c - self.half_thickness_rad(r))),
            );
            for i in 1..tip_samples {
                let u = i as f64 / tip_samples as f64;
                pts.push(polar(ra, c - beta_tip + 2.0 * beta_tip * u));
            }
            pts.extend(
                flank_r
                    .iter()
                    .rev()
                    .map(|&r| polar(r, c + self.half_thickness_rad(r))),
            );
            if rf < rb {
                pts.push(polar(rf, c + beta_start));
            }
            let (a0, a1) = (c + beta_start, c + pitch - beta_start);
            for i in 1..root_samples {
                let u = i as f64 / root_samples as f64;
                pts.push(polar(rf, a0 + (a1 - a0) * u));
            }
        }
        pts
    }
}

/// The meshing pair: tooth counts, common module [m] and pressure angle [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearPair {
    pub z1: u32,
    pub z2: u32,
    pub module_m: f64,
    pub pressure_angle_rad: f64,
}

impl GearPair {
    pub fn gear1(&self) -> GearGeometry {
        GearGeometry {
            teeth: self.z1,
            module_m: self.module_m,
            pressure_angle_rad: self.pressure_angle_rad,
        }
    }

    pub fn gear2(&self) -> GearGeometry {
        GearGeometry {
            teeth: self.z2,
            module_m: self.module_m,
            pressure_angle_rad: self.pressure_angle_rad,
        }
    }

    /// a = (z1 + z2) m / 2.
    pub fn centre_distance_m(&self) -> f64 {
        0.5 * f64::from(self.z1 + self.z2) * self.module_m
    }

    /// Pitch point (where the pitch circles touch), nominal centres.
    pub fn pitch_point_m(&self) -> [f64; 2] {
        [self.gear1().pitch_radius_m(), 0.0]
    }

    /// Line of action of the drive flanks (gear 1 driving counter-clockwise), nominal
    /// centres: from the tangency point T1 = r_b1 (cos α, −sin α) on gear 1's base circle
    /// up through the pitch point to T2 on gear 2's, with the active contact from where it
    /// enters gear 2's tip circle (below the pitch point) to where it leaves gear 1's.
    pub fn line_of_action_m(&self) -> LineOfAction {
        let (g1, g2) = (self.gear1(), self.gear2());
        let (s, c) = self.pressure_angle_rad.sin_cos();
        let a = self.centre_distance_m();
        let t1 = [g1.base_radius_m() * c, -g1.base_radius_m() * s];
        let dir = [s, c];
        let length = a * s;
        let s_exit = (g1.tip_radius_m().powi(2) - g1.base_radius_m().powi(2))
            .sqrt()
            .min(length);
        let s_enter =
            (length - (g2.tip_radius_m().powi(2) - g2.base_radius_m().powi(2)).sqrt()).max(0.0);
        LineOfAction {
            t1,
            dir,
            length_m: length,
            active_m: [s_enter, s_exit],
        }
    }
}

/// A line of action: from T1 along `dir` for `length_m`; contact is possible for arc
/// positions s in `active_m` (metres from T1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineOfAction {
    pub t1: [f64; 2],
    pub dir: [f64; 2],
    pub length_m: f64,
    pub active_m: [f64; 2],
}

impl LineOfAction {
    pub fn at(&self, s_m: f64) -> [f64; 2] {
        [
            self.t1[0] + s_m * self.dir[0],
            self.t1[1] + s_m * self.dir[1],
        ]
    }
}

/// Rotations [rad] and centre offsets [m] (lateral motion, exaggerated by the caller).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GearPose {
    pub phi1_rad: f64,
    pub phi2_rad: f64,
    pub offset1_m: [f64; 2],
    pub offset2_m: [f64; 2],
}

/// Colours; `contact` marks the active line of action and the contact points, so the
/// caller can colour it by contact state (drive flank, back flank, separated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearStyle {
    pub gear1: Rgba,
    pub gear2: Rgba,
    pub outline: Rgba,
    pub outline_width_px: f32,
    pub contact: Rgba,
    pub contact_width_px: f32,
    /// Pitch and base circles and the full line of action; None hides them.
    pub guides: Option<Rgba>,
}

impl Default for GearStyle {
    fn default() -> Self {
        Self {
            gear1: [0.55, 0.66, 0.80, 1.0],
            gear2: [0.80, 0.68, 0.50, 1.0],
            outline: [0.12, 0.13, 0.16, 1.0],
            outline_width_px: 1.3,
            contact: [0.85, 0.15, 0.15, 1.0],
            contact_width_px: 3.0,
            guides: Some([0.35, 0.35, 0.40, 0.6]),
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct GearInstance {
    centre_m: [f32; 2],
    cos_sin: [f32; 2],
    color: u32,
}

const VERTEX_ATTRS: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![0 => Float32x2];
const INSTANCE_ATTRS: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![1 => Float32x2, 2 => Float32x2, 3 => Unorm8x4];

/// Pixels per flank sample and per circle segment: finer is invisible, coarser shows facets.
const PX_PER_FLANK_SAMPLE: f64 = 5.0;
const PX_PER_CIRCLE_SEGMENT: f64 = 4.0;

/// Points on a circle of `r_m`, about [`PX_PER_CIRCLE_SEGMENT`] apart at `px_per_m`.
fn circle_segments(r_m: f64, px_per_m: f64, min: usize, max: usize) -> usize {
    ((TAU * r_m * px_per_m / PX_PER_CIRCLE_SEGMENT).ceil() as usize).clamp(min, max)
}

/// Where both gears sit: centres [m] and rotations [rad] of gear 1 and gear 2.
pub(crate) fn placement(pair: &GearPair, pose: &GearPose) -> ([[f64; 2]; 2], [f64; 2]) {
    let a = pair.centre_distance_m();
    let centres = [pose.offset1_m, [a + pose.offset2_m[0], pose.offset2_m[1]]];
    // Gear 2 turns clockwise; at φ2 = 0 a tooth space faces gear 1 (angle π).
    let rotations = [pose.phi1_rad, PI + PI / f64::from(pair.z2) - pose.phi2_rad];
    (centres, rotations)
}

/// `pts` of gear `g`'s frame placed in the plot [m].
pub(crate) fn place(
    pts: &[[f64; 2]],
    centres: &[[f64; 2]; 2],
    rotations: &[f64; 2],
    g: usize,
) -> Vec<[f32; 2]> {
    let (s, c) = rotations[g].sin_cos();
    pts.iter()
        .map(|p| {
            [
                (centres[g][0] + c * p[0] - s * p[1]) as f32,
                (centres[g][1] + s * p[0] + c * p[1]) as f32,
            ]
        })
        .collect()
}

/// Flank samples for a view of `px_per_m` (level of detail: a tooth is 2.25 modules tall).
pub(crate) fn samples_per_flank(pair: &GearPair, px_per_m: f64) -> usize {
    let tooth_px = 2.25 * pair.module_m * px_per_m;
    ((tooth_px / PX_PER_FLANK_SAMPLE).ceil() as usize).clamp(3, 24)
}

/// Points on a circle of `r_m` [m], about [`PX_PER_CIRCLE_SEGMENT`] apart, closed.
pub(crate) fn circle_m(r: f64, px_per_m: f64) -> Vec<[f64; 2]> {
    let n = circle_segments(r, px_per_m, 32, 1024);
    (0..=n)
        .map(|i| {
            let t = TAU * i as f64 / n as f64;
            [r * t.cos(), r * t.sin()]
        })
        .collect()
}

/// Everything drawn over the gear bodies, in plot metres: lines (outlines, bores, index
/// marks, guides, line of action; colour and width [px]), the contact points and the pitch
/// point. Shared by the GPU renderer and vector output.
pub(crate) fn gear_marks(
    pair: &GearPair,
    pose: &GearPose,
    style: &GearStyle,
    px_per_m: f64,
    outlines_m: &[Vec<[f64; 2]>; 2],
) -> (
    Vec<(Vec<[f32; 2]>, Rgba, f32)>,
    Vec<[f32; 2]>,
    [[f32; 2]; 1],
) {
    let (centres, rotations) = placement(pair, pose);
    let place = |pts: &[[f64; 2]], g: usize| place(pts, &centres, &rotations, g);
    let circle = |r: f64| circle_m(r, px_per_m);
    let closed = |mut v: Vec<[f32; 2]>| {
        if let Some(&first) = v.first() {
            v.push(first);
        }
        v
    };
    let gears = [pair.gear1(), pair.gear2()];
    let mut owned: Vec<(Vec<[f32; 2]>, Rgba, f32)> = Vec::new();
    if let Some(guide) = style.guides {
        for (g, gear) in gears.iter().enumerate() {
            owned.push((place(&circle(gear.pitch_radius_m()), g), guide, 1.0));
            owned.push((
                place(&circle(gear.base_radius_m()), g),
                [guide[0], guide[1], guide[2], guide[3] * 0.5],
                1.0,
            ));
        }
    }
    for g in 0..2 {
        owned.push((
            closed(place(&outlines_m[g], g)),
            style.outline,
            style.outline_width_px,
        ));
        owned.push((
            place(&circle(gears[g].bore_radius_m()), g),
            style.outline,
            style.outline_width_px,
        ));
        // Index mark on tooth 0 so rotation is visible in the full view.
        let (r0, r1) = (gears[g].bore_radius_m(), 0.8 * gears[g].root_radius_m());
        owned.push((
            place(&[[r0, 0.0], [r1, 0.0]], g),
            style.outline,
            style.outline_width_px * 1.5,
        ));
    }
    // Line of action, translated with gear 1 (whose flanks define the contact points).
    let loa = pair.line_of_action_m();
    let shift = |p: [f64; 2]| {
        [
            (p[0] + pose.offset1_m[0]) as f32,
            (p[1] + pose.offset1_m[1]) as f32,
        ]
    };
    if let Some(guide) = style.guides {
        owned.push((
            vec![shift(loa.at(0.0)), shift(loa.at(loa.length_m))],
            guide,
            1.0,
        ));
    }
    owned.push((
        vec![
            shift(loa.at(loa.active_m[0])),
            shift(loa.at(loa.active_m[1])),
        ],
        style.contact,
        style.contact_width_px,
    ));
    // Contact points: where gear 1's drive flanks cross the active line of action
    // (rigid-body kinematics of gear 1; separation/impact is shown by `contact`).
    let g1 = gears[0];
    let rb1 = g1.base_radius_m();
    let beta_base = g1.half_thickness_rad(rb1);
    let alpha = pair.pressure_angle_rad;
    let mut contacts = Vec::new();
    for k in 0..pair.z1 {
        let b = pose.phi1_rad + TAU * f64::from(k) / f64::from(pair.z1) + beta_base;
        // The flank's involute meets the line where its unwound string touches the base
        // circle at T1 (polar angle −α): roll angle b + α.
        let s = rb1 * (b + alpha).rem_euclid(TAU);
        if (loa.active_m[0]..=loa.active_m[1]).contains(&s) {
            contacts.push(shift(loa.at(s)));
        }
    }
    let pitch_marker = [shift(pair.pitch_point_m())];
    (owned, contacts, pitch_marker)
}

/// Mesh of both gear bodies, rebuilt only when the pair or the level of detail changes.
struct GearMesh {
    pair: GearPair,
    samples_per_flank: usize,
    outlines_m: [Vec<[f64; 2]>; 2],
    /// Index ranges and base vertices of gear 1 and gear 2 in the shared buffers.
    index_ranges: [std::ops::Range<u32>; 2],
    base_vertex: [i32; 2],
}

/// Both gears of a [`GearPair`]: filled bodies (instanced mesh), outlines, guides (pitch and
/// base circles, line of action), the active line of action and the contact points in the
/// contact colour. `prepare` per frame, then `paint`.
pub struct GearRenderer {
    fill_pipeline: wgpu::RenderPipeline,
    uniform: UniformBlock,
    vertices: GrowBuffer,
    indices: GrowBuffer,
    instances: GrowBuffer,
    mesh: Option<GearMesh>,
    lines: LineRenderer,
    points: PointRenderer,
    viewport: Option<Viewport>,
}

impl GearRenderer {
    pub fn new(device: &wgpu::Device, format: PassFormat) -> Result<Self, RenderError> {
        let fill_pipeline = super::gpu_scope(device, "creating the gear pipeline", || {
            let layout = UniformBlock::layout(device, "gear2d uniform layout");
            let shader = pipeline::shader(
                device,
                "gear2d.wgsl",
                concat!(
                    include_str!("../../../shaders/plot2d.wgsl"),
                    include_str!("../../../shaders/gear2d.wgsl"),
                ),
            );
            let p = pipeline::build(
                device,
                format,
                &PipelineSpec {
                    label: "gear2d",
                    shader: &shader,
                    bind_group_layout: &layout,
                    buffers: &[
                        Some(wgpu::VertexBufferLayout {
                            array_stride: 8,
                            step_mode: wgpu::VertexStepMode::Vertex,
                            attributes: &VERTEX_ATTRS,
                        }),
                        Some(wgpu::VertexBufferLayout {
                            array_stride: std::mem::size_of::<GearInstance>() as u64,
                            step_mode: wgpu::VertexStepMode::Instance,
                            attributes: &INSTANCE_ATTRS,
                        }),
                    ],
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    depth_test: false,
                    depth_write: false,
                    blend: true,
                },
            );
            (
                p,
                UniformBlock::new(
                    device,
                    &layout,
                    "gear2d uniform",
                    std::mem::size_of::<PlotUniform>() as u64,
                ),
            )
        })?;
        let (fill_pipeline, uniform) = fill_pipeline;
        Ok(Self {
            fill_pipeline,
            uniform,
            vertices: GrowBuffer::new(device, "gear vertices", wgpu::BufferUsages::VERTEX),
            indices: GrowBuffer::new(device, "gear indices", wgpu::BufferUsages::INDEX),
            instances: GrowBuffer::new(device, "gear instances", wgpu::BufferUsages::VERTEX),
            mesh: None,
            lines: LineRenderer::new(device, format)?,
            points: PointRenderer::new(device, format)?,
            viewport: None,
        })
    }

    /// Per frame: pose, style and view. The tooth mesh is rebuilt only when `pair` changes or
    /// the zoom changes its level of detail (flank samples ≈ every 5 px); outlines, guides
    /// and contact points are placed on the CPU (a few thousand points).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
        pair: &GearPair,
        pose: &GearPose,
        style: &GearStyle,
    ) -> Result<(), RenderError> {
        // Level of detail from the zoom: a tooth is 2.25 m tall.
        let x_span = (view.x_range[1] - view.x_range[0])
            .abs()
            .max(f64::MIN_POSITIVE);
        let px_per_m = f64::from(view.viewport.width_px) / x_span;
        let samples = samples_per_flank(pair, px_per_m);
        if self
            .mesh
            .as_ref()
            .is_none_or(|m| m.pair != *pair || m.samples_per_flank != samples)
        {
            self.mesh = Some(self.build_mesh(device, queue, pair, samples, px_per_m)?);
        }
        let Some(mesh) = self.mesh.as_ref() else {
            return Ok(());
        };

        let (centres, rotations) = placement(pair, pose);
        let colors = [style.gear1, style.gear2];
        let instances: Vec<GearInstance> = (0..2)
            .map(|g| GearInstance {
                centre_m: [centres[g][0] as f32, centres[g][1] as f32],
                cos_sin: [rotations[g].cos() as f32, rotations[g].sin() as f32],
                color: pack_rgba(colors[g]),
            })
            .collect();
        self.instances
            .write(device, queue, bytemuck::cast_slice(&instances))?;
        queue.write_buffer(
            &self.uniform.buffer,
            0,
            bytemuck::bytes_of(&PlotUniform::from_view(view)),
        );
        self.viewport = Some(view.viewport);

        let (owned, contacts, pitch_marker) =
            gear_marks(pair, pose, style, px_per_m, &mesh.outlines_m);
        let polylines: Vec<Polyline<'_>> = owned
            .iter()
            .map(|(pts, color, width_px)| Polyline {
                points: pts,
                color: *color,
                width_px: *width_px,
            })
            .collect();
        self.lines.prepare(device, queue, view, &polylines)?;

        let clouds = [
            PointCloud {
                points: &contacts,
                colors: PointColors::Uniform(style.contact),
                diameter_px: 8.0,
            },
            PointCloud {
                points: &pitch_marker,
                colors: PointColors::Uniform(style.outline),
                diameter_px: 4.0,
            },
        ];
        self.points.prepare(device, queue, view, &clouds)?;
        Ok(())
    }

    /// Triangulates both bodies. Long thin triangles are slow on tile-based software
    /// rasterisers, so instead of a fan to the outline the body is a coarse ring (bore to
    /// just below the root circle) and the teeth are a band of short quads between the outline
    /// and a circle slightly inside the ring.
    fn build_mesh(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pair: &GearPair,
        samples_per_flank: usize,
        px_per_m: f64,
    ) -> Result<GearMesh, RenderError> {
        let gears = [pair.gear1(), pair.gear2()];
        for g in &gears {
            g.validate()?;
        }
        let mut vertices: Vec<[f32; 2]> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut index_ranges = [0..0, 0..0];
        let mut base_vertex = [0i32; 2];
        let mut outlines_m: [Vec<[f64; 2]>; 2] = [Vec::new(), Vec::new()];
        let polar = |r: f64, ang: f64| [(r * ang.cos()) as f32, (r * ang.sin()) as f32];
        for (g, gear) in gears.iter().enumerate() {
            let outline = gear.outline_m(samples_per_flank);
            let base = vertices.len();
            base_vertex[g] = i32::try_from(base)
                .map_err(|_| RenderError::InvalidInput("gear mesh too large".into()))?;
            let local = |v: usize| (v - base) as u32;
            let start = indices.len() as u32;

            // Body ring; its chords stay outside the band's inner circle.
            let m = gear.module_m;
            let r_body = gear.root_radius_m() - 0.1 * m;
            let n_body = circle_segments(r_body, px_per_m, 48, 256);
            let r_band = (r_body * (std::f64::consts::PI / n_body as f64).cos() - 0.05 * m)
                .min(gear.root_radius_m() - 0.25 * m);
            let r_bore = gear.bore_radius_m();
            let ring0 = vertices.len();
            for i in 0..n_body {
                let ang = TAU * i as f64 / n_body as f64;
                vertices.push(polar(r_bore, ang));
                vertices.push(polar(r_body, ang));
            }
            for i in 0..n_body {
                let j = (i + 1) % n_body;
                let (b0, o0) = (local(ring0 + 2 * i), local(ring0 + 2 * i + 1));
                let (b1, o1) = (local(ring0 + 2 * j), local(ring0 + 2 * j + 1));
                indices.extend_from_slice(&[b0, o0, o1, b0, o1, b1]);
            }

            // Tooth band: the outline is star-shaped, so each outline point pairs with the
            // band-circle point at its polar angle.
            let band0 = vertices.len();
            for p in &outline {
                let ang = p[1].atan2(p[0]);
                vertices.push([p[0] as f32, p[1] as f32]);
                vertices.push(polar(r_band, ang));
            }
            let n = outline.len();
            for i in 0..n {
                let j = (i + 1) % n;
                let (o0, b0) = (local(band0 + 2 * i), local(band0 + 2 * i + 1));
                let (o1, b1) = (local(band0 + 2 * j), local(band0 + 2 * j + 1));
                indices.extend_from_slice(&[b0, o0, o1, b0, o1, b1]);
            }
            index_ranges[g] = start..indices.len() as u32;
            outlines_m[g] = outline;
        }
        self.vertices
            .write(device, queue, bytemuck::cast_slice(&vertices))?;
        self.indices
            .write(device, queue, bytemuck::cast_slice(&indices))?;
        Ok(GearMesh {
            pair: *pair,
            samples_per_flank,
            outlines_m,
            index_ranges,
            base_vertex,
        })
    }

    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (Some(viewport), Some(mesh)) = (self.viewport, self.mesh.as_ref()) else {
            return;
        };
        if !viewport.apply(pass) {
            return;
        }
        pass.set_pipeline(&self.fill_pipeline);
        pass.set_bind_group(0, &self.uniform.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.buffer().slice(..));
        pass.set_vertex_buffer(
            1,
            self.instances
                .slice(2 * std::mem::size_of::<GearInstance>() as u64),
        );
        pass.set_index_buffer(self.indices.buffer().slice(..), wgpu::IndexFormat::Uint32);
        for g in 0..2u32 {
            let gi = g as usize;
            pass.draw_indexed(
                mesh.index_ranges[gi].clone(),
                mesh.base_vertex[gi],
                g..g + 1,
            );
        }
        self.lines.paint(pass);
        self.points.paint(pass);
    }
}
