//! Anti-aliased 2-D point clouds of discs, squares, triangles or diamonds ([`MarkerShape`]).
//!
//! Two paths, chosen by the number of points:
//! - up to [`PointRenderer::DENSITY_THRESHOLD`] points: instanced quads with an analytic
//!   edge of the mark's shape (exact per-point drawing order);
//! - above it: order-independent density splatting (see `shaders/points_density.wgsl`),
//!   done in `prepare`/`set_view`, so a frame only copies one texture. All clouds then
//!   share the largest diameter; uniformly coloured clouds keep their shapes, per-point
//!   colours are drawn as discs. On a software rasteriser (lavapipe) a point quad costs
//!   about a microsecond, so 10^6 quads take seconds; the splat takes milliseconds. On a
//!   GPU it runs as a compute shader, on a CPU adapter in plain Rust (same arithmetic).
//!
//! Every shape has the area of the disc of the cloud's diameter (so no class looks heavier
//! than another), with the sizes of [`crate::vector::marker_polygon`], which the vector
//! output draws.

use super::gpu_buffer::GrowBuffer;
use super::instanced::PlotLayer;
use super::pipeline::{self, PipelineSpec};
use super::{pack_rgba, pack_rgba8, PassFormat, PlotView, RenderError, Rgba, Viewport};
use crate::scene::MarkerShape;

/// Colour of a cloud: one for all points, or one per point (sRGB bytes, straight alpha).
#[derive(Clone, Copy, Debug)]
pub enum PointColors<'a> {
    Uniform(Rgba),
    PerPoint(&'a [[u8; 4]]),
}

/// One point cloud in data coordinates; non-finite points are skipped.
#[derive(Clone, Copy, Debug)]
pub struct PointCloud<'a> {
    pub points: &'a [[f32; 2]],
    pub colors: PointColors<'a>,
    /// Disc diameter in pixels.
    pub diameter_px: f32,
}

/// One mark as the shaders read it (`PointIn` in `points2d.wgsl`, `Point` in
/// `points_density.wgsl`: 24 bytes, the same layout in both).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct PointInstance {
    pos: [f32; 2],
    color: u32,
    diameter_px: f32,
    /// [`shape_code`] of the mark.
    shape: u32,
    _pad: u32,
}

const POINT_ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Unorm8x4, 2 => Float32, 3 => Uint32];

/// The number a shader knows a shape by (the `SHAPE_*` constants of `marker_shape.wgsl`,
/// which `points2d.wgsl` and `points_density.wgsl` are loaded after).
fn shape_code(shape: MarkerShape) -> u32 {
    match shape {
        MarkerShape::Circle => 0,
        MarkerShape::Square => 1,
        MarkerShape::TriangleUp => 2,
        MarkerShape::TriangleDown => 3,
        MarkerShape::Diamond => 4,
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct DensityUniform {
    scale: [f32; 2],
    origin: [f32; 2],
    size_px: [u32; 2],
    n_points: u32,
    radius_px: f32,
    n_channels: u32,
    per_point: u32,
    _pad: [u32; 2],
    colors: [[f32; 4]; MAX_CLOUD_CHANNELS],
    /// [`shape_code`] of each cloud's marks (per-point colours: discs).
    shapes: [u32; MAX_CLOUD_CHANNELS],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct CompositeUniform {
    origin_px: [f32; 2],
    _pad: [f32; 2],
}

const SPLAT_WORKGROUP: u32 = 256;
const RESOLVE_WORKGROUP: u32 = 16;
/// Uniformly coloured clouds get one accumulation channel each, up to this many; beyond,
/// or with per-point colours, the four channels r, g, b, alpha are used.
const MAX_CLOUD_CHANNELS: usize = 4;

/// How the density path accumulates colour.
#[derive(Clone, Copy, Debug, PartialEq)]
enum DensityColors {
    /// One channel per cloud; the instance colour field holds the cloud index.
    Clouds {
        colors: [Rgba; MAX_CLOUD_CHANNELS],
        shapes: [u32; MAX_CLOUD_CHANNELS],
        n: usize,
    },
    PerPoint,
}

/// Compute pipelines and buffers of the density path.
struct DensityPath {
    splat: wgpu::ComputePipeline,
    resolve: wgpu::ComputePipeline,
    splat_layout: wgpu::BindGroupLayout,
    resolve_layout: wgpu::BindGroupLayout,
    composite: wgpu::RenderPipeline,
    composite_layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    composite_uniform: wgpu::Buffer,
    accum: GrowBuffer,
    /// Resolved colour of the viewport, recreated when the viewport size changes.
    texture: Option<(wgpu::Texture, [u32; 2])>,
    composite_bind_group: Option<wgpu::BindGroup>,
    active: bool,
    colors: DensityColors,
    /// Splat on the CPU and upload the sums: on a software adapter the "GPU" is the same
    /// CPU, and plain Rust beats compute-shader atomics there several times over (measured on
    /// lavapipe when this was written; `gearscope bench --figures` measures the views today).
    cpu_splat: bool,
    cpu_sums: Vec<u32>,
}

/// Point clouds in plot data coordinates, see the module doc for the two paths.
pub struct PointRenderer {
    layer: PlotLayer<PointInstance>,
    n_points: u32,
    viewport: Option<Viewport>,
    scratch: Vec<PointInstance>,
    density: DensityPath,
    max_diameter_px: f32,
    density_threshold: usize,
    /// Whether `instances` holds `scratch` (the CPU splat does not need the upload).
    instances_uploaded: bool,
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl DensityPath {
    fn new(device: &wgpu::Device, format: PassFormat) -> Self {
        let shader = pipeline::shader(
            device,
            "points_density.wgsl",
            concat!(
                include_str!("../../../shaders/marker_shape.wgsl"),
                include_str!("../../../shaders/points_density.wgsl"),
            ),
        );
        let storage_texture = wgpu::BindGroupLayoutEntry {
            binding: 3,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format: wgpu::TextureFormat::Rgba8Unorm,
                view_dimension: wgpu::TextureViewDimension::D2,
            },
            count: None,
        };
        // Separate layouts: the sums are atomic (read-write) while splatting and plain
        // read-only while resolving, which must be different usage scopes.
        let splat_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("points splat layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::COMPUTE),
                storage_entry(1, true),
                storage_entry(2, false),
            ],
        });
        let resolve_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("points resolve layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::COMPUTE),
                storage_texture,
                storage_entry(4, true),
            ],
        });
        let compute = |entry: &'static str, bgl: &wgpu::BindGroupLayout| {
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(entry),
                bind_group_layouts: &[Some(bgl)],
                immediate_size: 0,
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&layout),
                module: &shader,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let composite_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("points composite layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let composite_shader = pipeline::shader(
            device,
            "points_composite.wgsl",
            include_str!("../../../shaders/points_composite.wgsl"),
        );
        let composite = pipeline::build(
            device,
            format,
            &PipelineSpec {
                label: "points composite",
                shader: &composite_shader,
                bind_group_layout: &composite_layout,
                buffers: &[],
                topology: wgpu::PrimitiveTopology::TriangleList,
                depth_test: false,
                depth_write: false,
                blend: true,
            },
        );
        let buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        Self {
            splat: compute("splat", &splat_layout),
            resolve: compute("resolve", &resolve_layout),
            splat_layout,
            resolve_layout,
            composite,
            composite_layout,
            uniform: buffer(
                "points density uniform",
                std::mem::size_of::<DensityUniform>() as u64,
                wgpu::BufferUsages::UNIFORM,
            ),
            composite_uniform: buffer(
                "points composite uniform",
                std::mem::size_of::<CompositeUniform>() as u64,
                wgpu::BufferUsages::UNIFORM,
            ),
            accum: GrowBuffer::new(device, "points density sums", wgpu::BufferUsages::STORAGE),
            texture: None,
            composite_bind_group: None,
            active: false,
            colors: DensityColors::PerPoint,
            cpu_splat: device.adapter_info().device_type == wgpu::DeviceType::Cpu,
            cpu_sums: Vec::new(),
        }
    }

    /// Splats `points` (also uploaded to `gpu_points` unless splatting on the CPU) for
    /// `view` and resolves them into the viewport texture; submits its own commands.
    fn run(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
        points: &[PointInstance],
        gpu_points: &GrowBuffer,
        radius_px: f32,
    ) -> Result<(), RenderError> {
        let n_points = u32::try_from(points.len()).map_err(|_| {
            RenderError::InvalidInput(format!("{} points is too many", points.len()))
        })?;
        let vp = view.viewport;
        let size = [vp.width_px.max(1), vp.height_px.max(1)];
        let (scale, origin) = view.ndc_transform();
        let (n_channels, per_point, colors, shapes) = match self.colors {
            DensityColors::Clouds { colors, shapes, n } => {
                (n.clamp(1, MAX_CLOUD_CHANNELS) as u32, 0, colors, shapes)
            }
            DensityColors::PerPoint => (
                4,
                1,
                [[0.0; 4]; MAX_CLOUD_CHANNELS],
                [0; MAX_CLOUD_CHANNELS],
            ),
        };
        let u = DensityUniform {
            scale,
            origin,
            size_px: size,
            n_points,
            radius_px,
            n_channels,
            per_point,
            _pad: [0; 2],
            colors,
            shapes,
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        let c = CompositeUniform {
            origin_px: [vp.x_px as f32, vp.y_px as f32],
            _pad: [0.0; 2],
        };
        queue.write_buffer(&self.composite_uniform, 0, bytemuck::bytes_of(&c));

        let accum_bytes = u64::from(size[0]) * u64::from(size[1]) * u64::from(n_channels) * 4;
        let mut rebind = self.accum.reserve(device, accum_bytes)?;
        if self.texture.as_ref().is_none_or(|(_, s)| *s != size) {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("points density colour"),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            self.texture = Some((texture, size));
            rebind = true;
        }
        let Some((texture, _)) = self.texture.as_ref() else {
            return Ok(());
        };
        let tex_view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        if rebind || self.composite_bind_group.is_none() {
            self.composite_bind_group =
                Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("points composite"),
                    layout: &self.composite_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: self.composite_uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&tex_view),
                        },
                    ],
                }));
        }
        // Cheap to recreate, and they follow reallocated buffers.
        let accum_binding = wgpu::BufferBinding {
            buffer: self.accum.buffer(),
            offset: 0,
            size: std::num::NonZeroU64::new(accum_bytes),
        };
        let splat_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("points splat"),
            layout: &self.splat_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: gpu_points.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Buffer(accum_binding.clone()),
                },
            ],
        });
        let resolve_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("points resolve"),
            layout: &self.resolve_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&tex_view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Buffer(accum_binding),
                },
            ],
        });

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("points density"),
        });
        if self.cpu_splat {
            splat_cpu(&mut self.cpu_sums, points, &u);
            queue.write_buffer(self.accum.buffer(), 0, bytemuck::cast_slice(&self.cpu_sums));
        } else {
            encoder.clear_buffer(self.accum.buffer(), 0, Some(accum_bytes));
        }
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("points density"),
                timestamp_writes: None,
            });
            if !self.cpu_splat {
                pass.set_bind_group(0, &splat_bind_group, &[]);
                pass.set_pipeline(&self.splat);
                // 2-D dispatch: one dimension is limited to 65535 workgroups.
                let groups = n_points.div_ceil(SPLAT_WORKGROUP);
                let max = device.limits().max_compute_workgroups_per_dimension;
                let gx = groups.min(max).max(1);
                pass.dispatch_workgroups(gx, groups.div_ceil(gx).max(1), 1);
            }
            pass.set_bind_group(0, &resolve_bind_group, &[]);
            pass.set_pipeline(&self.resolve);
            pass.dispatch_workgroups(
                size[0].div_ceil(RESOLVE_WORKGROUP),
                size[1].div_ceil(RESOLVE_WORKGROUP),
                1,
            );
        }
        queue.submit([encoder.finish()]);
        Ok(())
    }
}

/// CPU version of the `splat` compute shader (same arithmetic): fills `sums` with the
/// fixed-point optical depths of `points` per pixel and channel.
fn splat_cpu(sums: &mut Vec<u32>, points: &[PointInstance], u: &DensityUniform) {
    const FIXED: f32 = 256.0;
    const MAX_TAU: f32 = 5.5;
    let (w, h, nc) = (
        u.size_px[0] as usize,
        u.size_px[1] as usize,
        u.n_channels as usize,
    );
    sums.clear();
    sums.resize(w * h * nc, 0);
    let (wf, hf) = (w as f32, h as f32);
    // ln() per point is the costliest step: remember the last (alpha, diameter) pair, since
    // consecutive points nearly always share it.
    let mut last_key = (f32::NAN, f32::NAN);
    let mut last_tau = 0.0f32;
    let mut tau_of = |alpha: f32, diameter_px: f32| {
        if (alpha, diameter_px) != last_key {
            let a = (alpha * (diameter_px * diameter_px).clamp(0.0, 1.0)).min(0.996);
            last_tau = (-(1.0 - a).ln()).min(MAX_TAU) * FIXED;
            last_key = (alpha, diameter_px);
        }
        last_tau
    };
    for p in points {
        let ndc_x = (p.pos[0] - u.origin[0]) * u.scale[0];
        let ndc_y = (p.pos[1] - u.origin[1]) * u.scale[1];
        let px = (ndc_x * 0.5 + 0.5) * wf;
        let py = (0.5 - ndc_y * 0.5) * hf;
        if !(px >= 0.0 && py >= 0.0 && px < wf && py < hf) {
            continue;
        }
        let base = (py as usize * w + px as usize) * nc;
        if u.per_point == 1 {
            let c = p.color.to_le_bytes().map(|b| f32::from(b) / 255.0);
            let tau = tau_of(c[3], p.diameter_px);
            for ch in 0..3 {
                let v = &mut sums[base + ch];
                *v = v.saturating_add((tau * c[ch] + 0.5) as u32);
            }
            let v = &mut sums[base + 3];
            *v = v.saturating_add((tau + 0.5) as u32);
        } else {
            let k = (p.color as usize).min(nc - 1);
            let tau = tau_of(u.colors[k][3], p.diameter_px);
            let v = &mut sums[base + k];
            *v = v.saturating_add((tau + 0.5) as u32);
        }
    }
}

impl PointRenderer {
    /// Clouds with more points in total than this use the density path.
    pub const DENSITY_THRESHOLD: usize = 50_000;

    pub fn new(device: &wgpu::Device, format: PassFormat) -> Result<Self, RenderError> {
        super::gpu_scope(device, "creating the point pipelines", || Self {
            layer: PlotLayer::new(
                device,
                format,
                "points2d",
                concat!(
                    include_str!("../../../shaders/plot2d.wgsl"),
                    include_str!("../../../shaders/marker_shape.wgsl"),
                    include_str!("../../../shaders/points2d.wgsl"),
                ),
                &POINT_ATTRS,
                "points2d instances",
                wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE,
            ),
            n_points: 0,
            viewport: None,
            scratch: Vec::new(),
            density: DensityPath::new(device, format),
            max_diameter_px: 1.0,
            density_threshold: Self::DENSITY_THRESHOLD,
            instances_uploaded: false,
        })
    }

    /// Overrides [`Self::DENSITY_THRESHOLD`] (0 = always density, `usize::MAX` = never).
    pub fn set_density_threshold(&mut self, points: usize) {
        self.density_threshold = points;
    }

    /// Splat dense clouds on the CPU (default on CPU adapters) or with the compute shader
    /// (default on GPUs); applies from the next `prepare` or `set_view`.
    pub fn set_cpu_splat(&mut self, on_cpu: bool) {
        self.density.cpu_splat = on_cpu;
    }

    /// Whether the last `prepare` chose the density path.
    pub fn uses_density(&self) -> bool {
        self.density.active
    }

    /// Uploads the clouds as discs (see [`Self::prepare_shaped`]).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
        clouds: &[PointCloud<'_>],
    ) -> Result<(), RenderError> {
        self.prepare_shaped(device, queue, view, clouds, &[])
    }

    /// Uploads the clouds (drawn in order, later clouds on top, on the instanced path) and
    /// the view; cloud `i` is drawn in `shapes[i]` (discs where `shapes` ends). A copy of
    /// the points is kept for [`Self::set_view`] (24 bytes per point).
    pub fn prepare_shaped(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
        clouds: &[PointCloud<'_>],
        shapes: &[MarkerShape],
    ) -> Result<(), RenderError> {
        let shape_of = |i: usize| shape_code(shapes.get(i).copied().unwrap_or_default());
        self.scratch.clear();
        self.max_diameter_px = 1.0;
        let total: usize = clouds.iter().map(|c| c.points.len()).sum();
        self.density.active = total > self.density_threshold;
        let uniform_colors: Option<Vec<Rgba>> = clouds
            .iter()
            .map(|c| match c.colors {
                PointColors::Uniform(rgba) => Some(rgba),
                PointColors::PerPoint(_) => None,
            })
            .collect();
        // Density path with uniformly coloured clouds: instances carry the cloud index.
        let cloud_channels = match &uniform_colors {
            Some(cs) if self.density.active && !cs.is_empty() && cs.len() <= MAX_CLOUD_CHANNELS => {
                let mut colors = [[0.0; 4]; MAX_CLOUD_CHANNELS];
                colors[..cs.len()].copy_from_slice(cs);
                let mut cloud_shapes = [0; MAX_CLOUD_CHANNELS];
                for (i, s) in cloud_shapes.iter_mut().enumerate().take(cs.len()) {
                    *s = shape_of(i);
                }
                self.density.colors = DensityColors::Clouds {
                    colors,
                    shapes: cloud_shapes,
                    n: cs.len(),
                };
                true
            }
            _ => {
                self.density.colors = DensityColors::PerPoint;
                false
            }
        };
        for (index, cloud) in clouds.iter().enumerate() {
            let diameter_px = cloud.diameter_px.max(0.0);
            let shape = shape_of(index);
            self.max_diameter_px = self.max_diameter_px.max(diameter_px);
            let finite = |p: &[f32; 2]| p[0].is_finite() && p[1].is_finite();
            match cloud.colors {
                PointColors::Uniform(c) => {
                    let color = if cloud_channels {
                        index as u32
                    } else {
                        pack_rgba(c)
                    };
                    self.scratch
                        .extend(cloud.points.iter().filter(|p| finite(p)).map(|&pos| {
                            PointInstance {
                                pos,
                                color,
                                diameter_px,
                                shape,
                                _pad: 0,
                            }
                        }));
                }
                PointColors::PerPoint(colors) => {
                    if colors.len() != cloud.points.len() {
                        return Err(RenderError::InvalidInput(format!(
                            "point cloud has {} points but {} colours",
                            cloud.points.len(),
                            colors.len()
                        )));
                    }
                    self.scratch.extend(
                        cloud
                            .points
                            .iter()
                            .zip(colors)
                            .filter(|(p, _)| finite(p))
                            .map(|(&pos, &c)| PointInstance {
                                pos,
                                color: pack_rgba8(c),
                                diameter_px,
                                shape,
                                _pad: 0,
                            }),
                    );
                }
            }
        }
        self.n_points = u32::try_from(self.scratch.len()).map_err(|_| {
            RenderError::InvalidInput(format!("{} points is too many", self.scratch.len()))
        })?;
        // The CPU splat reads `scratch` directly: no need to upload 24 bytes per point.
        self.instances_uploaded = false;
        if !(self.density.active && self.density.cpu_splat) {
            self.upload_instances(device, queue)?;
        }
        self.set_view(device, queue, view)
    }

    fn upload_instances(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<(), RenderError> {
        self.layer
            .instances
            .write(device, queue, bytemuck::cast_slice(&self.scratch))?;
        self.instances_uploaded = true;
        Ok(())
    }

    /// Changes only the data → viewport mapping (re-splats on the density path).
    pub fn set_view(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &PlotView,
    ) -> Result<(), RenderError> {
        self.layer.write_view(queue, view);
        self.viewport = Some(view.viewport);
        if self.density.active && self.n_points > 0 && !view.viewport.is_empty() {
            if !self.density.cpu_splat && !self.instances_uploaded {
                self.upload_instances(device, queue)?;
            }
            let radius_px = 0.5 * self.max_diameter_px.max(1.0);
            super::gpu_scope(device, "splatting the point cloud", || {
                self.density.run(
                    device,
                    queue,
                    view,
                    &self.scratch,
                    &self.layer.instances,
                    radius_px,
                )
            })??;
        }
        Ok(())
    }

    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let Some(viewport) = self.viewport else {
            return;
        };
        if self.n_points == 0 || !viewport.apply(pass) {
            return;
        }
        if self.density.active {
            if let Some(bg) = &self.density.composite_bind_group {
                pass.set_pipeline(&self.density.composite);
                pass.set_bind_group(0, bg, &[]);
                pass.draw(0..3, 0..1);
            }
            return;
        }
        self.layer.paint(pass, self.n_points);
    }
}
