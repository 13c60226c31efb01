//! (a) Lines and points: a sine, a 10^6-vertex chirp, 10^6 noisy samples and a few markers.

use std::f64::consts::PI;
use std::time::Instant;

use anyhow::Result;
use gearscope_render::*;

use crate::harness::{linear_axes, plot_view, prepare_axes, Frame, Renderers, Scene};
use crate::TIMED_FRAMES;

/// Small deterministic PRNG (xorshift64*), to avoid a dependency.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    fn normal(&mut self) -> f64 {
        let u = self.next_f64().max(1e-300);
        let v = self.next_f64();
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

/// A sine polyline, a 10^6-vertex chirp, 10^6 noisy samples in two clouds and a few
/// per-point-coloured markers, with axes in SI units.
pub struct PlotScene {
    sine: Vec<[f32; 2]>,
    chirp: Vec<[f32; 2]>,
    clouds: [Vec<[f32; 2]>; 2],
    markers: Vec<[f32; 2]>,
    marker_colors: Vec<[u8; 4]>,
    view: Option<PlotView>,
}

const AMPLITUDE_M: f64 = 2e-5;
const DURATION_S: f64 = 0.1;

impl PlotScene {
    pub fn new() -> Self {
        let f_hz = 30.0;
        let sine = (0..=2000)
            .map(|i| {
                let t = DURATION_S * f64::from(i) / 2000.0;
                [t as f32, (AMPLITUDE_M * (2.0 * PI * f_hz * t).sin()) as f32]
            })
            .collect();
        let n_chirp = 1_000_000;
        let chirp = (0..n_chirp)
            .map(|i| {
                let t = DURATION_S * i as f64 / (n_chirp - 1) as f64;
                let phase = 2.0 * PI * (50.0 * t + 0.5 * 4000.0 * t * t);
                [
                    t as f32,
                    (0.35 * AMPLITUDE_M * phase.sin() - 0.6 * AMPLITUDE_M) as f32,
                ]
            })
            .collect();
        // 10^6 noisy samples, split by the sign of the noise into two clouds.
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let (mut above, mut below) = (Vec::new(), Vec::new());
        for _ in 0..1_000_000 {
            let t = DURATION_S * rng.next_f64();
            let noise = 0.18 * rng.normal();
            let y = AMPLITUDE_M * ((2.0 * PI * f_hz * t).sin() + noise);
            if noise > 0.0 { &mut above } else { &mut below }.push([t as f32, y as f32]);
        }
        // Markers on the sine, coloured by time (per-point colours).
        let n_markers = 25;
        let markers = (0..n_markers)
            .map(|i| {
                let t = DURATION_S * (i as f64 + 0.5) / n_markers as f64;
                [t as f32, (AMPLITUDE_M * (2.0 * PI * f_hz * t).sin()) as f32]
            })
            .collect();
        let marker_colors = (0..n_markers)
            .map(|i| {
                let u = i as f32 / (n_markers - 1) as f32;
                [
                    (40.0 + 215.0 * u) as u8,
                    (180.0 - 120.0 * u) as u8,
                    (220.0 - 200.0 * u) as u8,
                    255,
                ]
            })
            .collect();
        Self {
            sine,
            chirp,
            clouds: [above, below],
            markers,
            marker_colors,
            view: None,
        }
    }

    fn axes() -> AxesSpec<'static> {
        linear_axes(
            "10^6 points, a 10^6-vertex chirp and y = A sin(2π·30 Hz·t)",
            "time t [s]",
            "displacement y1 [m]",
            AxesStyle::light(),
        )
    }
}

/// The view of the plot, zoomed in `zoom` times towards its bottom-left corner.
fn zoomed_view(size_px: [u32; 2], zoom: f64) -> PlotView {
    plot_view(
        size_px,
        [0.0, DURATION_S / zoom],
        [-1.6 * AMPLITUDE_M / zoom, 1.6 * AMPLITUDE_M / zoom],
    )
}

impl Scene for PlotScene {
    fn name(&self) -> &'static str {
        "a_lines_points"
    }

    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()> {
        let view = zoomed_view(size_px, 1.0);
        r.points.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[
                PointCloud {
                    points: &self.clouds[0],
                    colors: PointColors::Uniform([0.90, 0.45, 0.10, 0.35]),
                    diameter_px: 1.6,
                },
                PointCloud {
                    points: &self.clouds[1],
                    colors: PointColors::Uniform([0.16, 0.40, 0.75, 0.35]),
                    diameter_px: 1.6,
                },
            ],
        )?;
        r.markers.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[PointCloud {
                points: &self.markers,
                colors: PointColors::PerPoint(&self.marker_colors),
                diameter_px: 8.0,
            }],
        )?;
        r.lines.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[
                Polyline {
                    points: &self.chirp,
                    color: [0.10, 0.55, 0.25, 0.9],
                    width_px: 1.0,
                },
                Polyline {
                    points: &self.sine,
                    color: [0.80, 0.12, 0.10, 1.0],
                    width_px: 2.5,
                },
            ],
        )?;
        prepare_axes(r, gpu, size_px, &view, &Self::axes())?;
        self.view = Some(view);
        Ok(())
    }

    fn draw(&mut self, f: &mut Frame<'_>) -> Result<()> {
        f.plot(self.view, &Self::axes(), |r, pass| {
            r.grid.paint(pass);
            r.points.paint(pass);
            r.lines.paint(pass);
            r.markers.paint(pass);
        })
    }
}

/// Time of a pan/zoom of the 10^6-point cloud: `set_view` re-splats on the GPU.
pub fn time_point_zoom(r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<f64> {
    let t = Instant::now();
    for k in 0..TIMED_FRAMES {
        let view = zoomed_view(size_px, 1.0 + 0.1 * k as f64);
        r.points.set_view(&gpu.device, &gpu.queue, &view)?;
        gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
    }
    Ok(t.elapsed().as_secs_f64() * 1e3 / TIMED_FRAMES as f64)
}
