//! (b) A 3-D waterfall of synthetic spectra.

use anyhow::{Context as _, Result};
use gearscope_render::*;

use crate::harness::{Frame, Renderers, Scene, DARK_BG};

/// Synthetic waterfall: amplitude spectra of a resonant system excited at the first three
/// mesh-frequency harmonics, one spectrum per speed (order lines crossing a resonance).
pub struct WaterfallScene {
    n_params: usize,
    n_freqs: usize,
    heights: Vec<f32>,
    camera: OrbitCamera,
    viewport: Option<Viewport>,
}

const F_MAX_HZ: f64 = 6000.0;
const SPEED_RANGE_RPM: [f64; 2] = [600.0, 3000.0];
/// log10 of the amplitude [m] at the bottom and top of the box.
const LOG_AMPLITUDE_RANGE: [f64; 2] = [-9.5, -5.0];

impl WaterfallScene {
    pub fn new() -> Self {
        let (n_params, n_freqs) = (40, 1200);
        let (f_n, zeta) = (2200.0, 0.04); // resonance [Hz], damping ratio
        let gain = |f: f64| {
            let r = f / f_n;
            1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
        };
        let mut heights = Vec::with_capacity(n_params * n_freqs);
        for i in 0..n_params {
            let u = i as f64 / (n_params - 1) as f64;
            let rpm = SPEED_RANGE_RPM[0] + u * (SPEED_RANGE_RPM[1] - SPEED_RANGE_RPM[0]);
            let f_mesh = 50.0 * rpm / 60.0; // z1 = 50 teeth
            for j in 0..n_freqs {
                let f = F_MAX_HZ * j as f64 / (n_freqs - 1) as f64;
                let mut a = 2e-9 * gain(f);
                for k in 1..=3 {
                    let fk = f_mesh * f64::from(k);
                    a += 1e-7 / f64::from(k * k) * gain(fk) * (-((f - fk) / 25.0).powi(2)).exp();
                }
                let h = (a.log10() - LOG_AMPLITUDE_RANGE[0])
                    / (LOG_AMPLITUDE_RANGE[1] - LOG_AMPLITUDE_RANGE[0]);
                heights.push(h.clamp(0.0, 1.0) as f32);
            }
        }
        Self {
            n_params,
            n_freqs,
            heights,
            camera: OrbitCamera::default(),
            viewport: None,
        }
    }
}

impl Scene for WaterfallScene {
    fn name(&self) -> &'static str {
        "b_waterfall"
    }

    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()> {
        let (np, nf) = (self.n_params, self.n_freqs);
        r.surface.set_grid(
            &gpu.device,
            &gpu.queue,
            &SurfaceGrid {
                n_params: np,
                n_freqs: nf,
                heights: &self.heights,
            },
        )?;
        // Every 3rd spectrum as a line on the surface, and the box frame.
        let spectra = r.surface.row_lines(3);
        let edges = unit_box_edges();
        let mut lines: Vec<Line3d<'_>> = spectra
            .iter()
            .map(|s| Line3d {
                points: s,
                color: [1.0, 1.0, 1.0, 0.6],
                width_px: 1.2,
            })
            .collect();
        lines.extend(edges.iter().map(|e| Line3d {
            points: e,
            color: [0.6, 0.6, 0.65, 0.8],
            width_px: 1.0,
        }));
        r.surface.set_lines(&gpu.device, &gpu.queue, &lines)?;
        let viewport = Viewport::new(
            PixelRect::full(size_px).inset(30.0, 40.0, 30.0, 10.0),
            size_px,
        );
        r.surface.prepare(&gpu.queue, &viewport, &self.camera);
        self.viewport = Some(viewport);
        Ok(())
    }

    fn draw(&mut self, f: &mut Frame<'_>) -> Result<()> {
        let viewport = self.viewport.context("scene not prepared")?;
        let spec = Axes3dSpec {
            title: "Waterfall: synthetic mesh-frequency spectra vs. speed",
            x_label: "frequency [Hz]",
            y_label: "amplitude [m]",
            z_label: "speed [rpm]",
            x_range: [0.0, F_MAX_HZ],
            y_range: LOG_AMPLITUDE_RANGE,
            z_range: SPEED_RANGE_RPM,
            y_scale: AxisScale::Log10,
            style: AxesStyle::dark(),
            bounds_pt: None,
        };
        let camera = self.camera;
        f.render(
            DARK_BG,
            |r, pass| r.surface.paint(pass),
            |ui| draw_axes_3d(ui, &camera, &viewport, &spec),
        )
    }
}
