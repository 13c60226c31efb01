//! 3-D waterfall: a colour-mapped, lit height field in the unit box plus depth-tested 3-D
//! polylines, seen through an orbit camera.
//!
//! World coordinates are the unit box [0,1]^3: x = frequency, y = amplitude (the caller
//! normalises, linear or log, to 0..1), z = parameter.

use glam::{Mat4, Vec3};

use super::gpu_buffer::{GrowBuffer, UniformBlock};
use super::instanced::{draw_quads, quad_pipeline};
use super::pipeline::{self, PipelineSpec};
use super::{pack_rgba, PassFormat, RenderError, Rgba, Viewport};

/// Heights of the waterfall, row-major `[param][freq]`, each normalised to 0..1 (values
/// outside are clamped, non-finite ones drawn at 0).
#[derive(Clone, Copy, Debug)]
pub struct SurfaceGrid<'a> {
    pub n_params: usize,
    pub n_freqs: usize,
    pub heights: &'a [f32],
}

/// A 3-D polyline in unit-box coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Line3d<'a> {
    pub points: &'a [[f32; 3]],
    pub color: Rgba,
    pub width_px: f32,
}

/// The 12 edges of the unit box as 2-point polylines (for a frame around the waterfall).
pub fn unit_box_edges() -> Vec<[[f32; 3]; 2]> {
    let mut edges = Vec::with_capacity(12);
    for a in [0.0, 1.0] {
        for b in [0.0, 1.0] {
            edges.push([[0.0, a, b], [1.0, a, b]]);
            edges.push([[a, 0.0, b], [a, 1.0, b]]);
            edges.push([[a, b, 0.0], [a, b, 1.0]]);
        }
    }
    edges
}

/// The sides of the unit box away from an eye at `eye` (box coordinates, above the floor):
/// x = `near.0` and z = `near.1` are the planes towards the eye (0 or 1 each).
pub(crate) fn near_sides(eye: Vec3) -> (f32, f32) {
    (
        if eye.x >= 0.5 { 1.0 } else { 0.0 },
        if eye.z >= 0.5 { 1.0 } else { 0.0 },
    )
}

/// The edges of the unit box that frame its far walls (the floor, the back wall and the far
/// side wall) as seen from `eye` (box coordinates): the three edges at the near top corner
/// are left out, because they would cross the surface in front of the ridges behind them.
pub fn far_box_edges(eye: Vec3) -> Vec<[[f32; 3]; 2]> {
    let (x_near, z_near) = near_sides(eye);
    unit_box_edges()
        .into_iter()
        .filter(|[a, b]| {
            let along = |k: usize| a[k] != b[k];
            let at = |k: usize, v: f32| a[k] == v && b[k] == v;
            let near_top_x = along(0) && at(1, 1.0) && at(2, z_near);
            let near_top_z = along(2) && at(1, 1.0) && at(0, x_near);
            let near_upright = along(1) && at(0, x_near) && at(2, z_near);
            !(near_top_x || near_top_z || near_upright)
        })
        .collect()
}

/// Horizontal lines on the far walls (the back wall and the far side wall) at heights
/// `heights` (0..1 of the box), as seen from `eye` (box coordinates): a grid to read the
/// amplitude against, behind the surface.
pub fn far_wall_grid(eye: Vec3, heights: &[f32]) -> Vec<[[f32; 3]; 2]> {
    let (x_near, z_near) = near_sides(eye);
    let (x_far, z_far) = (1.0 - x_near, 1.0 - z_near);
    heights
        .iter()
        .filter(|h| (0.0..=1.0).contains(*h))
        .flat_map(|&h| {
            [
                [[0.0, h, z_far], [1.0, h, z_far]],
                [[x_far, h, 0.0], [x_far, h, 1.0]],
            ]
        })
        .collect()
}

/// The surface's colour map (`shaders/surface.wgsl`'s polynomial fit of viridis, sRGB), unlit:
/// for colour bars that match it.
pub fn viridis(t: f32) -> [f32; 4] {
    let t = t.clamp(0.0, 1.0);
    let c: [[f32; 3]; 7] = [
        [0.277_727_33, 0.005_407_344_5, 0.334_099_8],
        [0.105_093_04, 1.404_613_5, 1.384_590_2],
        [-0.330_861_83, 0.214_847_56, 0.095_095_16],
        [-4.634_230_5, -5.799_101, -19.332_441],
        [6.228_27, 14.179_933, 56.690_55],
        [4.776_385, -13.745_145, -65.353_03],
        [-5.435_456, 4.645_852_6, 26.312_435],
    ];
    let ch = |i: usize| {
        let v = c[0][i]
            + t * (c[1][i]
                + t * (c[2][i] + t * (c[3][i] + t * (c[4][i] + t * (c[5][i] + t * c[6][i])))));
        v.clamp(0.0, 1.0)
    };
    [ch(0), ch(1), ch(2), 1.0]
}

/// Orbit camera around `target`: yaw about +y (0 = looking from +z towards −z, positive
/// turns the eye towards +x), pitch above the x–z plane, distance in box units.
///
/// The data live in the unit box; the box is drawn stretched by `box_scale` (a figure makes
/// the amplitude axis taller or flatter to fill its panel). `target`, `distance` and
/// [`Self::eye`] are in the stretched ("display") space; [`Self::eye_in_box`] is the eye in
/// the box's own coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub yaw_rad: f32,
    pub pitch_rad: f32,
    pub distance: f32,
    pub fov_y_rad: f32,
    /// Drawn size of the unit box along x, y and z (1, 1, 1: a cube).
    pub box_scale: Vec3,
}

impl Default for OrbitCamera {
    /// A view from the front-right and above that shows the whole unit box, frequency
    /// increasing to the right and the last parameter row in front (the classic waterfall).
    fn default() -> Self {
        Self {
            target: Vec3::new(0.5, 0.3, 0.5),
            yaw_rad: 30.0f32.to_radians(),
            pitch_rad: 30.0f32.to_radians(),
            distance: 2.75,
            fov_y_rad: 35.0f32.to_radians(),
            box_scale: Vec3::ONE,
        }
    }
}

impl OrbitCamera {
    /// The eye in display space (see the type's note).
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.clamp(-1.55, 1.55).sin_cos();
        self.target + self.distance.max(1e-3) * Vec3::new(cp * sy, sp, cp * cy)
    }

    /// The eye in the unit box's coordinates (for shading and for which sides are near).
    pub fn eye_in_box(&self) -> Vec3 {
        self.eye() / self.scale()
    }

    /// A point of the unit box in display space.
    pub fn display_point(&self, p: Vec3) -> Vec3 {
        p * self.scale()
    }

    fn scale(&self) -> Vec3 {
        self.box_scale.max(Vec3::splat(1e-3))
    }

    /// Projection × view of display space, for a viewport of the given aspect; depth 0..1.
    fn display_view_proj(&self, aspect: f32) -> Mat4 {
        let d = self.distance.max(1e-3);
        let proj = Mat4::perspective_rh(self.fov_y_rad, aspect, 0.02 * d, 10.0 * d);
        proj * Mat4::look_at_rh(self.eye(), self.target, Vec3::Y)
    }

    /// Projection × view × the box's stretch: unit-box coordinates to clip space, for a
    /// viewport of the given aspect (width / height); depth 0..1.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.display_view_proj(aspect) * Mat4::from_scale(self.scale())
    }

    /// The same view from the distance at which the unit box (heights 0..1) fills `fill` of
    /// the viewport's half-width or half-height in normalised coordinates, whichever binds
    /// first, and centred on it: a figure's box then uses its canvas at any aspect.
    pub fn fitted(&self, viewport: &Viewport, fill: f32) -> OrbitCamera {
        self.fitted_into(viewport, [-fill, -fill, fill, fill])
    }

    /// The same view (yaw, pitch, stretch) from the distance and target at which the box's
    /// projection just fits the rectangle `ndc` = [x0, y0, x1, y1] of normalised device
    /// coordinates (y up), binding on its width or height, and is centred in it.
    pub fn fitted_into(&self, viewport: &Viewport, ndc: [f32; 4]) -> OrbitCamera {
        let corners: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let mut cam = OrbitCamera {
            target: self.display_point(Vec3::splat(0.5)),
            ..*self
        };
        let aspect = viewport.aspect();
        let (w, h) = (
            (ndc[2] - ndc[0]).abs().max(1e-3),
            (ndc[3] - ndc[1]).abs().max(1e-3),
        );
        let centre = (0.5 * (ndc[0] + ndc[2]), 0.5 * (ndc[1] + ndc[3]));
        let extent = |c: &OrbitCamera| {
            let m = c.view_proj(aspect);
            corners.iter().fold(
                (
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                ),
                |(x0, x1, y0, y1), p| {
                    let clip = m * p.extend(1.0);
                    if clip.w <= 1e-6 {
                        return (
                            f32::NEG_INFINITY,
                            f32::INFINITY,
                            f32::NEG_INFINITY,
                            f32::INFINITY,
                        );
                    }
                    let n = clip.truncate() / clip.w;
                    (x0.min(n.x), x1.max(n.x), y0.min(n.y), y1.max(n.y))
                },
            )
        };
        let size = self.scale().max_element();
        // Distance and target depend on each other a little off the view's centre (the
        // perspective): alternate until both settle.
        for _ in 0..4 {
            // The box's projected size falls with distance: bisect for the one that fills.
            let (mut near, mut far) = (0.5 * size, 40.0 * size);
            for _ in 0..36 {
                cam.distance = 0.5 * (near + far);
                let (x0, x1, y0, y1) = extent(&cam);
                if ((x1 - x0) / w).max((y1 - y0) / h) > 1.0 {
                    near = cam.distance;
                } else {
                    far = cam.distance;
                }
            }
            cam.distance = far;
            // Move the projected box's centre onto the rectangle's: shift the target (and
            // the eye with it) by the display-space offset between the points seen there
            // (two passes are enough for the small perspective change).
            for _ in 0..2 {
                let (x0, x1, y0, y1) = extent(&cam);
                let m = cam.display_view_proj(aspect);
                let inv = m.inverse();
                let c = m * cam.target.extend(1.0);
                let depth = c.z / c.w;
                let seen_at = |x: f32, y: f32| {
                    let p = inv * glam::Vec4::new(x, y, depth, 1.0);
                    p.truncate() / p.w
                };
                cam.target +=
                    seen_at(0.5 * (x0 + x1), 0.5 * (y0 + y1)) - seen_at(centre.0, centre.1);
            }
        }
        cam
    }

    /// Unit-box point → target pixel (y down) inside `viewport`; None behind the camera.
    pub fn project(&self, viewport: &Viewport, point: Vec3) -> Option<[f32; 2]> {
        let clip = self.view_proj(viewport.aspect()) * point.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        let r = viewport.rect();
        Some([
            r.x_px + (ndc.x * 0.5 + 0.5) * r.width_px,
            r.y_px + (0.5 - ndc.y * 0.5) * r.height_px,
        ])
    }
}

/// The height field's mesh on the CPU (shared by the GPU surface and vector output): vertex
/// positions and normals, row-major `[param][column]`, with the frequency bins max-pooled
/// into at most `max_columns` columns.
pub(crate) struct SurfaceMesh {
    pub n_params: usize,
    pub n_cols: usize,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
}

impl SurfaceMesh {
    pub fn build(
        grid: &SurfaceGrid<'_>,
        max_columns: usize,
        max_rows: usize,
    ) -> Result<SurfaceMesh, RenderError> {
        let (np, nf) = (grid.n_params, grid.n_freqs);
        if np < 2 || nf < 2 || grid.heights.len() != np * nf {
            return Err(RenderError::InvalidInput(format!(
                "surface grid {np}×{nf} needs ≥ 2×2 points and {} heights, got {}",
                np * nf,
                grid.heights.len()
            )));
        }
        // More frequency columns (or parameter rows) than pixels only cost triangles:
        // max-pool them (keeps the peaks) into at most `max_columns` (`max_rows`), each at
        // the centre of the bins it covers.
        let clean = |v: f32| {
            if v.is_finite() {
                v.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let pools = |n: usize, max: usize| -> Vec<(usize, usize)> {
            let m = n.min(max.max(2));
            (0..m)
                .map(|c| (c * n / m, ((c + 1) * n / m).max(c * n / m + 1)))
                .collect()
        };
        let centre = |(a, b): (usize, usize), n: usize| 0.5 * (a + b - 1) as f32 / (n - 1) as f32;
        let col_pools = pools(nf, max_columns);
        let row_pools = pools(np, max_rows);
        let xs: Vec<f32> = col_pools.iter().map(|&p| centre(p, nf)).collect();
        let zs: Vec<f32> = row_pools.iter().map(|&p| centre(p, np)).collect();
        let nc = col_pools.len();
        let mut heights = Vec::with_capacity(row_pools.len() * nc);
        for &(i0, i1) in &row_pools {
            for &(j0, j1) in &col_pools {
                let mut h = 0.0f32;
                for i in i0..i1 {
                    let row = &grid.heights[i * nf..(i + 1) * nf];
                    h = row[j0..j1].iter().map(|&v| clean(v)).fold(h, f32::max);
                }
                heights.push(h);
            }
        }
        let np = row_pools.len();
        let nf = nc;
        let h = |i: usize, j: usize| heights[i * nf + j];
        let mut positions = Vec::with_capacity(np * nf);
        let mut normals = Vec::with_capacity(np * nf);
        for i in 0..np {
            for j in 0..nf {
                // Central differences (one-sided at the border) for the normal.
                let (j0, j1) = (j.saturating_sub(1), (j + 1).min(nf - 1));
                let (i0, i1) = (i.saturating_sub(1), (i + 1).min(np - 1));
                let dhdx = (h(i, j1) - h(i, j0)) / (xs[j1] - xs[j0]).max(1e-9);
                let dhdz = (h(i1, j) - h(i0, j)) / (zs[i1] - zs[i0]).max(1e-9);
                let n = Vec3::new(-dhdx, 1.0, -dhdz).normalize_or(Vec3::Y);
                positions.push([xs[j], h(i, j), zs[i]]);
                normals.push(n.to_array());
            }
        }
        Ok(SurfaceMesh {
            n_params: np,
            n_cols: nf,
            positions,
            normals,
        })
    }
}

/// The surface shader's colour of a point (`shaders/surface.wgsl`'s `shade`): viridis by
/// height, one directional light, two-sided; sRGB out.
pub(crate) fn shade(world: Vec3, normal: Vec3, eye: Vec3) -> Rgba {
    let to_linear = |c: f32| {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let to_srgb = |c: f32| {
        if c <= 0.003_130_8 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
    };
    let v = (eye - world).normalize_or(Vec3::Y);
    let mut n = normal.normalize_or(Vec3::Y);
    if n.dot(v) < 0.0 {
        n = -n;
    }
    let l = LIGHT_DIR.normalize();
    let h = (l + v).normalize_or(Vec3::Y);
    let diffuse = n.dot(l).max(0.0);
    let specular = n.dot(h).max(0.0).powf(48.0) * 0.12;
    let base = viridis(world.y);
    let c = |i: usize| {
        to_srgb((to_linear(base[i]) * (0.45 + 0.7 * diffuse) + specular).clamp(0.0, 1.0))
    };
    [c(0), c(1), c(2), 1.0]
}

/// Direction towards the surface's light (world space, not normalised).
const LIGHT_DIR: Vec3 = Vec3::new(-0.35, 1.0, 0.55);

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct CameraUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    viewport_px: [f32; 2],
    depth_bias_ndc: f32,
    _pad: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct SurfaceVertex {
    pos: [f32; 3],
    normal: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Segment3d {
    p0: [f32; 3],
    p1: [f32; 3],
    color: u32,
    width_px: f32,
}

const VERTEX_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
const SEGMENT_ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Unorm8x4, 3 => Float32];

/// Depth bias of the 3-D lines towards the camera, in NDC depth (lines lying exactly on the
/// surface would otherwise z-fight with it).
const LINE_DEPTH_BIAS_NDC: f32 = 2e-4;

/// The waterfall: [`Self::set_grid`] (mesh, when the data change), [`Self::set_lines`]
/// (3-D polylines, e.g. [`Self::row_lines`] and [`unit_box_edges`]), [`Self::prepare`] (camera
/// and viewport, per frame), [`Self::paint`]. Depth-tested when the pass has depth.
pub struct SurfaceRenderer {
    surface_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    camera: UniformBlock,
    vertices: GrowBuffer,
    indices: GrowBuffer,
    segments: GrowBuffer,
    n_vertices: u32,
    n_indices: u32,
    n_segments: u32,
    viewport: Option<Viewport>,
    max_columns: usize,
    /// Vertex positions of the mesh, per parameter row.
    mesh_rows: Vec<Vec<[f32; 3]>>,
}

impl SurfaceRenderer {
    /// Works in passes without depth too, but then lines are simply drawn over the surface.
    pub fn new(device: &wgpu::Device, format: PassFormat) -> Result<Self, RenderError> {
        super::gpu_scope(device, "creating the surface pipelines", || {
            let layout = UniformBlock::layout(device, "surface camera layout");
            let surface_shader = pipeline::shader(
                device,
                "surface.wgsl",
                concat!(
                    include_str!("../../../shaders/camera3d.wgsl"),
                    include_str!("../../../shaders/surface.wgsl"),
                ),
            );
            let line_shader = pipeline::shader(
                device,
                "lines3d.wgsl",
                concat!(
                    include_str!("../../../shaders/camera3d.wgsl"),
                    include_str!("../../../shaders/capsule.wgsl"),
                    include_str!("../../../shaders/lines3d.wgsl"),
                ),
            );
            let surface_pipeline = pipeline::build(
                device,
                format,
                &PipelineSpec {
                    label: "surface",
                    shader: &surface_shader,
                    bind_group_layout: &layout,
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<SurfaceVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &VERTEX_ATTRS,
                    })],
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    depth_test: true,
                    depth_write: true,
                    blend: false,
                },
            );
            // Lines test against the surface but do not write depth, so overlapping
            // anti-aliased edges blend instead of cutting each other.
            let line_pipeline = quad_pipeline::<Segment3d>(
                device,
                format,
                "lines3d",
                &line_shader,
                &layout,
                &SEGMENT_ATTRS,
                true,
            );
            Self {
                surface_pipeline,
                line_pipeline,
                camera: UniformBlock::new(
                    device,
                    &layout,
                    "surface camera",
                    std::mem::size_of::<CameraUniform>() as u64,
                ),
                vertices: GrowBuffer::new(device, "surface vertices", wgpu::BufferUsages::VERTEX),
                indices: GrowBuffer::new(device, "surface indices", wgpu::BufferUsages::INDEX),
                segments: GrowBuffer::new(device, "surface lines", wgpu::BufferUsages::VERTEX),
                n_vertices: 0,
                n_indices: 0,
                n_segments: 0,
                viewport: None,
                max_columns: Self::DEFAULT_MAX_COLUMNS,
                mesh_rows: Vec::new(),
            }
        })
    }

    /// Frequency columns kept by [`Self::set_grid`] unless changed with
    /// [`Self::set_max_columns`]: about one per 2–3 pixels of a typical view. A triangle
    /// costs about a microsecond on a software rasteriser, so this bounds the frame time.
    pub const DEFAULT_MAX_COLUMNS: usize = 256;

    /// Limits the frequency resolution of the mesh (max-pooled); applies at the next
    /// [`Self::set_grid`].
    pub fn set_max_columns(&mut self, columns: usize) {
        self.max_columns = columns.max(2);
    }

    /// Builds and uploads the triangle mesh of the height field (when the data change).
    pub fn set_grid(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        grid: &SurfaceGrid<'_>,
    ) -> Result<(), RenderError> {
        let mesh = SurfaceMesh::build(grid, self.max_columns, usize::MAX)?;
        let (np, nf) = (mesh.n_params, mesh.n_cols);
        let n_vertices = u32::try_from(np * nf)
            .map_err(|_| RenderError::InvalidInput(format!("surface grid {np}×{nf} too large")))?;
        let vertices: Vec<SurfaceVertex> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(&pos, &normal)| SurfaceVertex { pos, normal })
            .collect();
        let mut indices = Vec::with_capacity((np - 1) * (nf - 1) * 6);
        for i in 0..np - 1 {
            for j in 0..nf - 1 {
                // Vertex ids fit in u32: checked above.
                let v = |ii: usize, jj: usize| (ii * nf + jj) as u32;
                indices.extend_from_slice(&[
                    v(i, j),
                    v(i, j + 1),
                    v(i + 1, j),
                    v(i + 1, j),
                    v(i, j + 1),
                    v(i + 1, j + 1),
                ]);
            }
        }
        self.vertices
            .write(device, queue, bytemuck::cast_slice(&vertices))?;
        self.indices
            .write(device, queue, bytemuck::cast_slice(&indices))?;
        self.n_vertices = n_vertices;
        self.n_indices = indices.len() as u32;
        self.mesh_rows = vertices
            .chunks_exact(nf)
            .map(|row| row.iter().map(|v| v.pos).collect())
            .collect();
        Ok(())
    }

    /// Every `step`-th row of the mesh (as decimated by [`Self::set_grid`]) and the last one,
    /// as 3-D polylines: spectrum lines that lie exactly on the surface's edges, for
    /// [`Self::set_lines`].
    pub fn row_lines(&self, step: usize) -> Vec<Vec<[f32; 3]>> {
        let n = self.mesh_rows.len();
        let step = step.max(1);
        (0..n)
            .filter(|i| i % step == 0 || *i + 1 == n)
            .map(|i| self.mesh_rows[i].clone())
            .collect()
    }

    /// Uploads the 3-D polylines drawn over the surface (e.g. one spectrum per parameter,
    /// the box frame); non-finite points break a line.
    pub fn set_lines(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        lines: &[Line3d<'_>],
    ) -> Result<(), RenderError> {
        let mut segs = Vec::new();
        for line in lines {
            let color = pack_rgba(line.color);
            for w in line.points.windows(2) {
                if w.iter().flatten().all(|v| v.is_finite()) {
                    segs.push(Segment3d {
                        p0: w[0],
                        p1: w[1],
                        color,
                        width_px: line.width_px.max(0.0),
                    });
                }
            }
        }
        self.n_segments = u32::try_from(segs.len()).map_err(|_| {
            RenderError::InvalidInput(format!("{} 3-D segments is too many", segs.len()))
        })?;
        self.segments
            .write(device, queue, bytemuck::cast_slice(&segs))?;
        Ok(())
    }

    /// Per-frame camera and viewport (cheap).
    pub fn prepare(&mut self, queue: &wgpu::Queue, viewport: &Viewport, camera: &OrbitCamera) {
        let light = LIGHT_DIR.normalize();
        let u = CameraUniform {
            view_proj: camera.view_proj(viewport.aspect()).to_cols_array_2d(),
            // Shading works in the box's coordinates (the surface's positions).
            eye: camera.eye_in_box().extend(1.0).to_array(),
            light_dir: light.extend(0.0).to_array(),
            viewport_px: [
                viewport.width_px.max(1) as f32,
                viewport.height_px.max(1) as f32,
            ],
            depth_bias_ndc: LINE_DEPTH_BIAS_NDC,
            _pad: 0.0,
        };
        queue.write_buffer(&self.camera.buffer, 0, bytemuck::bytes_of(&u));
        self.viewport = Some(*viewport);
    }

    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let Some(viewport) = self.viewport else {
            return;
        };
        if !viewport.apply(pass) {
            return;
        }
        pass.set_bind_group(0, &self.camera.bind_group, &[]);
        if self.n_indices > 0 {
            pass.set_pipeline(&self.surface_pipeline);
            let vb = u64::from(self.n_vertices) * std::mem::size_of::<SurfaceVertex>() as u64;
            pass.set_vertex_buffer(0, self.vertices.slice(vb));
            pass.set_index_buffer(
                self.indices.slice(u64::from(self.n_indices) * 4),
                wgpu::IndexFormat::Uint32,
            );
            pass.draw_indexed(0..self.n_indices, 0, 0..1);
        }
        if self.n_segments > 0 {
            draw_quads::<Segment3d>(
                pass,
                &self.line_pipeline,
                None,
                &self.segments,
                self.n_segments,
            );
        }
    }
}
