//! Render targets: the MSAA/depth attachments of a scene pass, and an offscreen texture with
//! PNG readback.

use std::path::PathBuf;
use std::sync::mpsc;

use super::{GpuContext, RenderError, Rgba};

/// What the pipelines of a render pass must match: colour format, MSAA sample count and the
/// depth format (None when the pass has no depth attachment, e.g. inside an egui callback).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassFormat {
    pub color: wgpu::TextureFormat,
    pub sample_count: u32,
    pub depth: Option<wgpu::TextureFormat>,
}

impl PassFormat {
    /// The scene format used for figures: `Rgba8Unorm` (gamma-encoded by the shaders),
    /// Depth32Float, and `sample_count` MSAA samples.
    pub fn figure(sample_count: u32) -> Self {
        Self {
            color: wgpu::TextureFormat::Rgba8Unorm,
            sample_count,
            depth: Some(wgpu::TextureFormat::Depth32Float),
        }
    }

    /// The same pass in another 8-bit unorm colour format (e.g. a window's `Bgra8Unorm`
    /// swapchain, so views can be copied into it).
    pub fn with_color(self, color: wgpu::TextureFormat) -> Self {
        Self { color, ..self }
    }

    pub(crate) fn multisample(&self) -> wgpu::MultisampleState {
        wgpu::MultisampleState {
            count: self.sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        }
    }

    /// Depth state for a pipeline: `test` = depth-tested 3-D geometry (Less, writes when
    /// `write`); otherwise the depth buffer is ignored (2-D layers, painter's order).
    pub(crate) fn depth_state(&self, test: bool, write: bool) -> Option<wgpu::DepthStencilState> {
        self.depth.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(test && write),
            depth_compare: Some(if test {
                wgpu::CompareFunction::LessEqual
            } else {
                wgpu::CompareFunction::Always
            }),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        })
    }
}

/// The multisampled colour and depth attachments of a scene pass, for any output view of the
/// same format and size (an offscreen texture or a window's surface texture).
pub struct FrameAttachments {
    format: PassFormat,
    size_px: [u32; 2],
    msaa_view: Option<wgpu::TextureView>,
    depth_view: Option<wgpu::TextureView>,
}

impl FrameAttachments {
    pub fn new(device: &wgpu::Device, format: PassFormat, size_px: [u32; 2]) -> Self {
        let size = wgpu::Extent3d {
            width: size_px[0].max(1),
            height: size_px[1].max(1),
            depth_or_array_layers: 1,
        };
        let make = |label, fmt, samples| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format: fmt,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let msaa_view = (format.sample_count > 1)
            .then(|| make("scene msaa colour", format.color, format.sample_count));
        let depth_view = format
            .depth
            .map(|d| make("scene depth", d, format.sample_count));
        Self {
            format,
            size_px,
            msaa_view,
            depth_view,
        }
    }

    /// Recreates the attachments when the output size changed (window resize).
    pub fn resize(&mut self, device: &wgpu::Device, size_px: [u32; 2]) {
        if size_px != self.size_px {
            *self = Self::new(device, self.format, size_px);
        }
    }

    pub fn format(&self) -> PassFormat {
        self.format
    }

    pub fn size_px(&self) -> [u32; 2] {
        self.size_px
    }

    /// Starts the scene pass: clears to `clear` (sRGB-encoded) and resolves the MSAA samples
    /// into `output` at the end of the pass. `output` must have this format and size.
    pub fn begin_pass<'e>(
        &'e self,
        encoder: &'e mut wgpu::CommandEncoder,
        output: &'e wgpu::TextureView,
        clear: Rgba,
    ) -> wgpu::RenderPass<'e> {
        let clear = wgpu::Color {
            r: f64::from(clear[0]),
            g: f64::from(clear[1]),
            b: f64::from(clear[2]),
            a: f64::from(clear[3]),
        };
        let color = match &self.msaa_view {
            // The samples are only needed until they are resolved: discard them.
            Some(msaa) => wgpu::RenderPassColorAttachment {
                view: msaa,
                depth_slice: None,
                resolve_target: Some(output),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Discard,
                },
            },
            None => stored_color_attachment(output, wgpu::LoadOp::Clear(clear)),
        };
        let depth = self
            .depth_view
            .as_ref()
            .map(|view| wgpu::RenderPassDepthStencilAttachment {
                view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            });
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(color)],
            depth_stencil_attachment: depth,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }
}

/// A colour attachment drawn into `view` itself (no MSAA resolve) and kept at the end.
fn stored_color_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    }
}

/// Begins a pass whose only attachment is `view` (single-sample colour, no depth), kept at
/// the end: e.g. egui drawn over a finished scene or into a window.
pub fn begin_color_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(stored_color_attachment(view, load))],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Offscreen `Rgba8Unorm` colour texture of width × height pixels with MSAA + depth
/// attachments and a reusable readback buffer.
pub struct OffscreenTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    attachments: FrameAttachments,
    readback: wgpu::Buffer,
    padded_row_bytes: u32,
}

const BYTES_PER_PIXEL: u32 = 4;

impl OffscreenTarget {
    /// A target of `size_px` = [width, height] with up to `max_samples` MSAA samples (4 is
    /// a good default; fewer when the adapter cannot).
    pub fn new(gpu: &GpuContext, size_px: [u32; 2], max_samples: u32) -> Result<Self, RenderError> {
        let mut format = PassFormat::figure(1);
        format.sample_count = gpu.supported_sample_count(format.color, format.depth, max_samples);
        Self::with_format(gpu, size_px, format)
    }

    /// A target with an explicit pass format, e.g. without depth for 2-D-only figures (with
    /// MSAA on a software adapter, clearing and storing the depth samples is a large part
    /// of a frame). The colour format is `Rgba8Unorm` or `Bgra8Unorm` (a window's swapchain
    /// format, so the target can be copied into it); [`Self::read_rgba`] returns RGBA either way.
    pub fn with_format(
        gpu: &GpuContext,
        size_px: [u32; 2],
        format: PassFormat,
    ) -> Result<Self, RenderError> {
        let [w, h] = size_px;
        let max_side = gpu.device.limits().max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max_side || h > max_side {
            return Err(RenderError::InvalidInput(format!(
                "target size {w}×{h} px outside 1..={max_side}"
            )));
        }
        if !matches!(
            format.color,
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Bgra8Unorm
        ) {
            return Err(RenderError::InvalidInput(format!(
                "offscreen targets are Rgba8Unorm or Bgra8Unorm (PNG readback), not {:?}",
                format.color
            )));
        }
        super::gpu_scope(&gpu.device, "creating the offscreen target", || {
            let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("offscreen colour"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: format.color,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let attachments = FrameAttachments::new(&gpu.device, format, size_px);
            // Texture-to-buffer copies need rows padded to 256 bytes.
            let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
            let padded_row_bytes = (w * BYTES_PER_PIXEL).div_ceil(align) * align;
            let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("offscreen readback"),
                size: u64::from(padded_row_bytes) * u64::from(h),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            Self {
                texture,
                view,
                attachments,
                readback,
                padded_row_bytes,
            }
        })
    }

    /// The resolved (single-sample) colour view: the `output` of the scene pass and the
    /// target of the overlay.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    pub fn size_px(&self) -> [u32; 2] {
        self.attachments.size_px()
    }

    pub fn format(&self) -> PassFormat {
        self.attachments.format()
    }

    pub fn attachments(&self) -> &FrameAttachments {
        &self.attachments
    }

    /// Starts a scene pass into this target, cleared to `clear`.
    pub fn begin_pass<'e>(
        &'e self,
        encoder: &'e mut wgpu::CommandEncoder,
        clear: Rgba,
    ) -> wgpu::RenderPass<'e> {
        self.attachments.begin_pass(encoder, &self.view, clear)
    }

    /// Copies the texture back to the CPU (waits for all submitted work).
    pub fn read_rgba(&self, gpu: &GpuContext) -> Result<image::RgbaImage, RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        let copy = TextureReadback::record_into(
            &mut encoder,
            &self.texture,
            self.readback.clone(),
            self.padded_row_bytes,
        );
        gpu.queue.submit([encoder.finish()]);
        copy.finish(gpu)
    }
}

/// `img` encoded as PNG (the caller writes the bytes: files are the application's business).
pub fn encode_png(img: &image::RgbaImage) -> Result<Vec<u8>, RenderError> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|source| RenderError::Png {
        path: PathBuf::from("(in memory)"),
        source,
    })?;
    Ok(bytes)
}

/// A texture copied into a mappable buffer and read back as RGBA8 once the copy has run: the
/// one readback path of offscreen targets and of window screenshots.
pub struct TextureReadback {
    buffer: wgpu::Buffer,
    size: [u32; 2],
    padded_row_bytes: u32,
    bgra: bool,
}

impl TextureReadback {
    /// Records the copy of the whole `texture` (8-bit RGBA or BGRA, with `COPY_SRC` usage) into
    /// `encoder`, into a new buffer; submit the encoder, then [`TextureReadback::finish`].
    pub fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
    ) -> TextureReadback {
        let (w, h) = (texture.width(), texture.height());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row_bytes = (w * BYTES_PER_PIXEL).div_ceil(align) * align;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("texture readback"),
            size: u64::from(padded_row_bytes) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self::record_into(encoder, texture, buffer, padded_row_bytes)
    }

    fn record_into(
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        buffer: wgpu::Buffer,
        padded_row_bytes: u32,
    ) -> TextureReadback {
        let (w, h) = (texture.width(), texture.height());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row_bytes),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        TextureReadback {
            buffer,
            size: [w, h],
            padded_row_bytes,
            bgra: texture.format() == wgpu::TextureFormat::Bgra8Unorm,
        }
    }

    /// Waits for the copy (submitted by the caller) and returns the pixels as RGBA8.
    pub fn finish(self, gpu: &GpuContext) -> Result<image::RgbaImage, RenderError> {
        let (tx, rx) = mpsc::channel();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            // The receiver lives until recv() below returns; a failed send only means
            // nobody waits any more.
            let _ = tx.send(r);
        });
        gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
        rx.recv().map_err(|_| RenderError::ReadbackLost)??;
        let [w, h] = self.size;
        let row_bytes = (w * BYTES_PER_PIXEL) as usize;
        let mut pixels = Vec::with_capacity(row_bytes * h as usize);
        {
            let mapped = self.buffer.get_mapped_range(..)?;
            for row in mapped.chunks_exact(self.padded_row_bytes as usize) {
                pixels.extend_from_slice(&row[..row_bytes]);
            }
        }
        self.buffer.unmap();
        if self.bgra {
            for px in pixels.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
        image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| {
            RenderError::InvalidInput(format!("readback of {w}×{h} px has the wrong length"))
        })
    }
}
