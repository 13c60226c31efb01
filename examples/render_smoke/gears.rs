//! (c) The gear pair, whole and zoomed on the mesh.

use std::f64::consts::PI;

use anyhow::Result;
use gearscope_render::*;

use crate::harness::{linear_axes, plot_viewport, prepare_axes, Frame, Renderers, Scene};

/// The gear pair z1 = 50, z2 = 75, m = 0.8 mm, α = 20°: full view or zoom on the mesh.
pub struct GearScene {
    pair: GearPair,
    pose: GearPose,
    zoom: bool,
    view: Option<PlotView>,
}

impl GearScene {
    pub fn new(zoom: bool) -> Self {
        let pair = GearPair {
            z1: 50,
            z2: 75,
            module_m: 0.8e-3,
            pressure_angle_rad: 20f64.to_radians(),
        };
        // A quarter pitch past the symmetric position, rigidly meshed.
        let phi1 = 0.25 * 2.0 * PI / f64::from(pair.z1);
        let pose = GearPose {
            phi1_rad: phi1,
            phi2_rad: phi1 * f64::from(pair.z1) / f64::from(pair.z2),
            ..Default::default()
        };
        Self {
            pair,
            pose,
            zoom,
            view: None,
        }
    }

    fn axes(&self) -> AxesSpec<'static> {
        linear_axes(
            if self.zoom {
                "Mesh zone: involute teeth, line of action and contact points"
            } else {
                "Gear pair z1 = 50, z2 = 75, m = 0.8 mm, α = 20°"
            },
            "x [m]",
            "y [m]",
            AxesStyle {
                grid: None,
                ..AxesStyle::light()
            },
        )
    }
}

impl Scene for GearScene {
    fn name(&self) -> &'static str {
        if self.zoom {
            "c_gears_mesh_zoom"
        } else {
            "c_gears_full"
        }
    }

    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()> {
        let viewport = plot_viewport(size_px);
        let a = self.pair.centre_distance_m();
        let r2 = self.pair.gear2().tip_radius_m();
        let r1 = self.pair.gear1().tip_radius_m();
        let view = if self.zoom {
            PlotView::equal_aspect(
                viewport,
                self.pair.pitch_point_m(),
                12.0 * self.pair.module_m,
            )
        } else {
            // Fit both gears: x spans −r1 … a + r2, y spans ±r2.
            let width = (1.06 * (a + r1 + r2)).max(1.06 * 2.0 * r2 * f64::from(viewport.aspect()));
            PlotView::equal_aspect(viewport, [0.5 * (a + r2 - r1), 0.0], width)
        };
        r.gears.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &self.pair,
            &self.pose,
            &GearStyle::default(),
        )?;
        prepare_axes(r, gpu, size_px, &view, &self.axes())?;
        self.view = Some(view);
        Ok(())
    }

    fn draw(&mut self, f: &mut Frame<'_>) -> Result<()> {
        f.plot(self.view, &self.axes(), |r, pass| r.gears.paint(pass))
    }
}
