//! What every scene draws with: the renderers, the `Scene` trait, one frame's render pass
//! and the axes shared by the 2-D plots.

use anyhow::{Context as _, Result};
use gearscope_render::*;

pub const LIGHT_BG: Rgba = [1.0, 1.0, 1.0, 1.0];
pub const DARK_BG: Rgba = [0.07, 0.075, 0.09, 1.0];

pub struct Renderers {
    pub lines: LineRenderer,
    /// The 10^6-point clouds (density path).
    pub points: PointRenderer,
    /// A few large markers with per-point colours (instanced path).
    pub markers: PointRenderer,
    /// Axes grid (under the data) and frame with ticks (over it), in target pixels.
    pub grid: LineRenderer,
    pub frame: LineRenderer,
    pub surface: SurfaceRenderer,
    pub gears: GearRenderer,
    pub overlay: Overlay,
}

impl Renderers {
    pub fn new(gpu: &GpuContext, format: PassFormat) -> Result<Self> {
        Ok(Self {
            lines: LineRenderer::new(&gpu.device, format)?,
            points: PointRenderer::new(&gpu.device, format)?,
            markers: PointRenderer::new(&gpu.device, format)?,
            grid: LineRenderer::new(&gpu.device, format)?,
            frame: LineRenderer::new(&gpu.device, format)?,
            surface: SurfaceRenderer::new(&gpu.device, format)?,
            gears: GearRenderer::new(&gpu.device, format)?,
            overlay: Overlay::new(&gpu.device, format),
        })
    }
}

/// A test figure: `prepare` uploads data for a target size, `draw` records and submits one
/// frame (scene pass + overlay).
pub trait Scene {
    fn name(&self) -> &'static str;
    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()>;
    fn draw(&mut self, f: &mut Frame<'_>) -> Result<()>;
}

/// What a scene draws a frame with: the renderers, the GPU and the target.
pub struct Frame<'a> {
    pub r: &'a mut Renderers,
    pub gpu: &'a GpuContext,
    pub target: &'a OffscreenTarget,
}

impl Frame<'_> {
    /// Records and submits one frame: the overlay's egui frame is prepared first, then one
    /// scene pass paints the primitives and the overlay on top (no second pass over the
    /// target).
    pub fn render(
        &mut self,
        clear: Rgba,
        paint: impl FnOnce(&Renderers, &mut wgpu::RenderPass<'static>),
        ui_fn: impl FnMut(&mut egui::Ui),
    ) -> Result<()> {
        let (gpu, target) = (self.gpu, self.target);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        self.r.overlay.prepare(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            target.size_px(),
            1.0,
            ui_fn,
        )?;
        {
            let mut pass = target.begin_pass(&mut encoder, clear).forget_lifetime();
            paint(self.r, &mut pass);
            self.r.overlay.paint(&mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Draws a prepared 2-D plot of `view` (an error before `prepare`) on the light
    /// background: `paint`, then the axes `spec` over it (the frame with its ticks, and the
    /// text in the overlay).
    pub fn plot(
        &mut self,
        view: Option<PlotView>,
        spec: &AxesSpec<'_>,
        paint: impl FnOnce(&Renderers, &mut wgpu::RenderPass<'static>),
    ) -> Result<()> {
        let view = view.context("scene not prepared")?;
        self.render(
            LIGHT_BG,
            |r, pass| {
                paint(r, pass);
                r.frame.paint(pass);
            },
            |ui| draw_axes_text(ui, &view, spec),
        )
    }
}

/// Uploads the axes lines of `view` (see `render::axes_lines`) into the grid and frame
/// renderers; the text is drawn by `draw_axes_text` in the overlay.
pub fn prepare_axes(
    r: &mut Renderers,
    gpu: &GpuContext,
    size_px: [u32; 2],
    view: &PlotView,
    spec: &AxesSpec<'_>,
) -> Result<()> {
    let lines = axes_lines(view, spec, 1.0);
    let pixels = PlotView::pixels(size_px);
    r.grid.prepare(
        &gpu.device,
        &gpu.queue,
        &pixels,
        &AxesLines::polylines(&lines.grid),
    )?;
    r.frame.prepare(
        &gpu.device,
        &gpu.queue,
        &pixels,
        &AxesLines::polylines(&lines.frame),
    )?;
    Ok(())
}

/// The plot area of a target of `size_px` (room for the axes around it).
pub fn plot_viewport(size_px: [u32; 2]) -> Viewport {
    Viewport::new(plot_rect(size_px, 1.0), size_px)
}

/// The data ranges `x_range` × `y_range` over the plot area of a target of `size_px`.
pub fn plot_view(size_px: [u32; 2], x_range: [f64; 2], y_range: [f64; 2]) -> PlotView {
    PlotView::new(plot_viewport(size_px), x_range, y_range)
}

/// Axes with linear scales, the title over the plot and no room for a key.
pub fn linear_axes(
    title: &'static str,
    x_label: &'static str,
    y_label: &'static str,
    style: AxesStyle,
) -> AxesSpec<'static> {
    AxesSpec {
        title,
        x_label,
        y_label,
        x_scale: AxisScale::Linear,
        y_scale: AxisScale::Linear,
        style,
        title_room_pt: None,
        key_room_pt: 0.0,
    }
}
