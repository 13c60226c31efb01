//! gearscope-render: the GPU renderer of gearscope's figures and views (wgpu; egui only for the
//! text/axes overlay), and the plain-data [`scene`]s it draws.
//!
//! The renderer knows nothing of the application: every primitive draws into a render pass
//! whose attachments are described by a [`PassFormat`], inside a [`Viewport`] of the target.
//! The same code therefore draws into an [`OffscreenTarget`] (PNG export, tests) or, later,
//! into a window surface through [`FrameAttachments`] or an egui-wgpu paint callback.
//!
//! Conventions
//! - Colours ([`Rgba`]) are sRGB-encoded ("gamma") floats 0..1 with straight alpha, like
//!   CSS or egui's `Color32`. Targets are `Rgba8Unorm` (egui wants a non-sRGB target), so the
//!   shaders blend in gamma space with premultiplied alpha and write gamma-encoded colours;
//!   lighting is computed in linear space and re-encoded.
//! - Pixel coordinates are physical pixels, origin at the top-left of the target, y down.
//!   Plot data coordinates have y up.
//! - Every primitive splits `prepare` (CPU work, buffer uploads; needs device/queue) from
//!   `paint` (records draws into an existing `RenderPass`), as egui-wgpu callbacks require.

mod axes3d;
mod context;
mod gears;
mod gpu_buffer;
mod instanced;
mod lines;
mod overlay;
mod pipeline;
mod points;
pub mod scene;
mod surface;
mod target;
pub mod vector;

pub use axes3d::{draw_axes_3d, Axes3dSpec};
pub use context::GpuContext;
pub use gears::{GearGeometry, GearPair, GearPose, GearRenderer, GearStyle, LineOfAction};
pub use lines::{LineRenderer, Polyline};
pub use overlay::{
    axes_lines, color32, draw_axes, draw_axes_text, format_tick, nice_ticks, plot_rect, si_text,
    AxesLines, AxesSpec, AxesStyle, AxisScale, Overlay, PixelPolyline, MIN_TEXT_PT,
};
pub use points::{PointCloud, PointColors, PointRenderer};
pub use surface::{unit_box_edges, viridis, Line3d, OrbitCamera, SurfaceGrid, SurfaceRenderer};
pub use target::{
    begin_color_pass, encode_png, FrameAttachments, OffscreenTarget, PassFormat, TextureReadback,
};

use std::path::PathBuf;

/// Errors of the renderer. Messages say what to do where the fix is known.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter found (backends tried: {tried}). Without a GPU, install Mesa's software \
         Vulkan driver: apt-get install mesa-vulkan-drivers libvulkan1 (or the GL alternative: \
         apt-get install libegl1 libgl1-mesa-dri, then run with WGPU_BACKEND=gl)"
    )]
    NoAdapter { tried: String },
    #[error("requesting a device from adapter `{adapter}` failed: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    #[error("GPU validation error while {context}: {message}")]
    Gpu {
        context: &'static str,
        message: String,
    },
    #[error("mapping the readback buffer failed: {0}")]
    BufferMap(#[from] wgpu::BufferAsyncError),
    #[error("reading the mapped readback buffer failed: {0}")]
    MappedRange(#[from] wgpu::MapRangeError),
    #[error("waiting for the GPU failed: {0}")]
    Poll(#[from] wgpu::PollError),
    #[error("the GPU dropped the readback callback before it reported")]
    ReadbackLost,
    #[error("vector output: {0}")]
    Vector(String),
    #[error("invalid render input: {0}")]
    InvalidInput(String),
    #[error("encoding PNG: {source}")]
    Png {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    #[error("{action} {path}: {source}")]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Colour: sRGB-encoded red, green, blue and straight alpha, each 0..1.
pub type Rgba = [f32; 4];

/// Packs an [`Rgba`] into the `Unorm8x4` vertex format (r in the lowest byte).
pub(crate) fn pack_rgba(c: Rgba) -> u32 {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u32;
    q(c[0]) | (q(c[1]) << 8) | (q(c[2]) << 16) | (q(c[3]) << 24)
}

/// Packs sRGB bytes (as egui's `Color32::to_array`, but straight alpha) for `Unorm8x4`.
pub(crate) fn pack_rgba8(c: [u8; 4]) -> u32 {
    u32::from_le_bytes(c)
}

/// An axis-aligned rectangle in physical pixels (origin top-left of the target, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelRect {
    pub x_px: f32,
    pub y_px: f32,
    pub width_px: f32,
    pub height_px: f32,
}

impl PixelRect {
    pub fn new(x_px: f32, y_px: f32, width_px: f32, height_px: f32) -> Self {
        Self {
            x_px,
            y_px,
            width_px,
            height_px,
        }
    }

    /// The whole target of `size_px` = [width, height].
    pub fn full(size_px: [u32; 2]) -> Self {
        Self::new(0.0, 0.0, size_px[0] as f32, size_px[1] as f32)
    }

    pub fn right_px(&self) -> f32 {
        self.x_px + self.width_px
    }

    pub fn bottom_px(&self) -> f32 {
        self.y_px + self.height_px
    }

    /// Shrinks by the given margins in pixels (never below zero size).
    pub fn inset(&self, left_px: f32, top_px: f32, right_px: f32, bottom_px: f32) -> Self {
        Self::new(
            self.x_px + left_px,
            self.y_px + top_px,
            (self.width_px - left_px - right_px).max(0.0),
            (self.height_px - top_px - bottom_px).max(0.0),
        )
    }
}

/// Where in a target of `target_size_px` a primitive draws: the rectangle is rounded to whole
/// pixels and clamped to the target, because wgpu rejects viewports and scissors outside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Viewport {
    pub x_px: u32,
    pub y_px: u32,
    pub width_px: u32,
    pub height_px: u32,
    pub target_size_px: [u32; 2],
}

impl Viewport {
    pub fn new(rect: PixelRect, target_size_px: [u32; 2]) -> Self {
        let [tw, th] = target_size_px;
        let clamp = |v: f32, max: u32| (v.round().max(0.0) as u32).min(max);
        let x0 = clamp(rect.x_px, tw);
        let y0 = clamp(rect.y_px, th);
        let x1 = clamp(rect.right_px(), tw).max(x0);
        let y1 = clamp(rect.bottom_px(), th).max(y0);
        Self {
            x_px: x0,
            y_px: y0,
            width_px: x1 - x0,
            height_px: y1 - y0,
            target_size_px,
        }
    }

    pub fn full(target_size_px: [u32; 2]) -> Self {
        Self::new(PixelRect::full(target_size_px), target_size_px)
    }

    pub fn is_empty(&self) -> bool {
        self.width_px == 0 || self.height_px == 0
    }

    pub fn rect(&self) -> PixelRect {
        PixelRect::new(
            self.x_px as f32,
            self.y_px as f32,
            self.width_px as f32,
            self.height_px as f32,
        )
    }

    /// Width / height (1 for an empty viewport, to keep projections finite).
    pub fn aspect(&self) -> f32 {
        if self.is_empty() {
            1.0
        } else {
            self.width_px as f32 / self.height_px as f32
        }
    }

    /// Restricts drawing to this viewport: NDC maps onto it and the scissor clips to it.
    /// Returns false (draw nothing) when it is empty.
    pub(crate) fn apply(&self, pass: &mut wgpu::RenderPass<'_>) -> bool {
        if self.is_empty() {
            return false;
        }
        pass.set_viewport(
            self.x_px as f32,
            self.y_px as f32,
            self.width_px as f32,
            self.height_px as f32,
            0.0,
            1.0,
        );
        pass.set_scissor_rect(self.x_px, self.y_px, self.width_px, self.height_px);
        true
    }
}

/// A 2-D plot: data ranges mapped linearly onto a viewport (x right, y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotView {
    pub viewport: Viewport,
    /// Data value at the left and right viewport edges.
    pub x_range: [f64; 2],
    /// Data value at the bottom and top viewport edges.
    pub y_range: [f64; 2],
}

impl PlotView {
    pub fn new(viewport: Viewport, x_range: [f64; 2], y_range: [f64; 2]) -> Self {
        Self {
            viewport,
            x_range,
            y_range,
        }
    }

    /// A view with equal data units per pixel on both axes, centred on `centre`, showing
    /// `width` data units across the viewport (used for the gear drawings, in metres).
    pub fn equal_aspect(viewport: Viewport, centre: [f64; 2], width: f64) -> Self {
        let height = width / f64::from(viewport.aspect());
        Self::new(
            viewport,
            [centre[0] - 0.5 * width, centre[0] + 0.5 * width],
            [centre[1] - 0.5 * height, centre[1] + 0.5 * height],
        )
    }

    /// The whole target in pixel coordinates (x right, y down, origin top-left): for
    /// decorations such as [`axes_lines`] that extend outside a plot's viewport.
    pub fn pixels(target_size_px: [u32; 2]) -> Self {
        let [w, h] = target_size_px.map(f64::from);
        Self::new(Viewport::full(target_size_px), [0.0, w], [h, 0.0])
    }

    /// Data point → target pixel (y down).
    pub fn data_to_px(&self, x: f64, y: f64) -> [f32; 2] {
        let r = self.viewport.rect();
        let u = (x - self.x_range[0]) / (self.x_range[1] - self.x_range[0]);
        let v = (y - self.y_range[0]) / (self.y_range[1] - self.y_range[0]);
        [
            r.x_px + (u as f32) * r.width_px,
            r.bottom_px() - (v as f32) * r.height_px,
        ]
    }

    /// Affine map data → NDC of the viewport for the shaders, ndc = (p − origin) · scale,
    /// as (scale, origin) with the origin at the range centre: subtracting before scaling
    /// keeps f32 precision in deep zooms (a scale-and-offset form cancels catastrophically).
    /// Degenerate ranges map to the centre instead of producing infinities.
    pub(crate) fn ndc_transform(&self) -> ([f32; 2], [f32; 2]) {
        let axis = |r: [f64; 2]| {
            let span = r[1] - r[0];
            let centre = 0.5 * (r[0] + r[1]);
            if span.abs() < f64::MIN_POSITIVE || !span.is_finite() {
                (0.0, centre as f32)
            } else {
                ((2.0 / span) as f32, centre as f32)
            }
        };
        let (sx, ox) = axis(self.x_range);
        let (sy, oy) = axis(self.y_range);
        ([sx, sy], [ox, oy])
    }
}

/// Uniform shared by the 2-D shaders: data → NDC map (see [`PlotView::ndc_transform`]) and
/// the viewport size in pixels.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct PlotUniform {
    pub scale: [f32; 2],
    pub origin: [f32; 2],
    pub viewport_px: [f32; 2],
    pub _pad: [f32; 2],
}

impl PlotUniform {
    pub fn from_view(view: &PlotView) -> Self {
        let (scale, origin) = view.ndc_transform();
        Self {
            scale,
            origin,
            viewport_px: [
                view.viewport.width_px.max(1) as f32,
                view.viewport.height_px.max(1) as f32,
            ],
            _pad: [0.0; 2],
        }
    }
}

/// Runs `f` inside a wgpu validation error scope and turns a captured error into
/// [`RenderError::Gpu`], so that invalid input becomes an error instead of a panic.
pub(crate) fn gpu_scope<T>(
    device: &wgpu::Device,
    context: &'static str,
    f: impl FnOnce() -> T,
) -> Result<T, RenderError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    match pollster::block_on(scope.pop()) {
        None => Ok(value),
        Some(e) => Err(RenderError::Gpu {
            context,
            message: e.to_string(),
        }),
    }
}
