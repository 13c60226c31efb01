//! Baselines: the fixed costs of a frame, without data.

use anyhow::Result;
use gearscope_render::*;

use crate::harness::{linear_axes, plot_view, prepare_axes, Frame, Renderers, Scene, LIGHT_BG};

/// Fixed costs: clear, resolve and readback, with no axes, egui axes, or GPU-line axes
/// with egui text.
pub struct BaselineScene {
    pub axes: BaselineAxes,
}

#[derive(Clone, Copy, PartialEq)]
pub enum BaselineAxes {
    None,
    /// `draw_axes`: everything with egui.
    Egui,
    /// `axes_lines` with the line renderer + `draw_axes_text`.
    Gpu,
}

impl BaselineScene {
    fn view(size_px: [u32; 2]) -> PlotView {
        plot_view(size_px, [0.0, 1.0], [0.0, 1.0])
    }

    fn spec() -> AxesSpec<'static> {
        linear_axes("Baseline", "x", "y", AxesStyle::light())
    }
}

impl Scene for BaselineScene {
    fn name(&self) -> &'static str {
        match self.axes {
            BaselineAxes::None => "baseline_clear",
            BaselineAxes::Egui => "baseline_axes_egui",
            BaselineAxes::Gpu => "baseline_axes_gpu",
        }
    }

    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()> {
        if self.axes == BaselineAxes::Gpu {
            prepare_axes(r, gpu, size_px, &Self::view(size_px), &Self::spec())?;
        }
        Ok(())
    }

    fn draw(&mut self, f: &mut Frame<'_>) -> Result<()> {
        let (view, spec, axes) = (Self::view(f.target.size_px()), Self::spec(), self.axes);
        f.render(
            LIGHT_BG,
            |r, pass| {
                if axes == BaselineAxes::Gpu {
                    r.grid.paint(pass);
                    r.frame.paint(pass);
                }
            },
            |ui| match axes {
                BaselineAxes::None => {}
                BaselineAxes::Egui => draw_axes(ui, &view, &spec),
                BaselineAxes::Gpu => draw_axes_text(ui, &view, &spec),
            },
        )
    }
}
