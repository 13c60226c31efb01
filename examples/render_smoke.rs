//! Smoke test of the GPU renderer: one figure per primitive, written to /tmp/render_smoke/,
//! with frame times (render + readback) at 800×500 and 1280×800.
//!
//! Run: `cargo run --example render_smoke`

use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use gearscope_render::*;

const OUT_DIR: &str = "/tmp/render_smoke";
const TIMED_FRAMES: usize = 9;

struct Renderers {
    lines: LineRenderer,
    /// The 10^6-point clouds (density path).
    points: PointRenderer,
    /// A few large markers with per-point colours (instanced path).
    markers: PointRenderer,
    /// Axes grid (under the data) and frame with ticks (over it), in target pixels.
    grid: LineRenderer,
    frame: LineRenderer,
    surface: SurfaceRenderer,
    gears: GearRenderer,
    overlay: Overlay,
}

/// A test figure: `prepare` uploads data for a target size, `draw` records and submits one
/// frame (scene pass + overlay).
trait Scene {
    fn name(&self) -> &'static str;
    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()>;
    fn draw(&mut self, r: &mut Renderers, gpu: &GpuContext, target: &OffscreenTarget)
        -> Result<()>;
}

/// Records and submits one frame: the overlay's egui frame is prepared first, then one
/// scene pass paints the primitives and the overlay on top (no second pass over the target).
fn render_frame(
    r: &mut Renderers,
    gpu: &GpuContext,
    target: &OffscreenTarget,
    clear: Rgba,
    paint: impl FnOnce(&Renderers, &mut wgpu::RenderPass<'static>),
    ui_fn: impl FnMut(&mut egui::Ui),
) -> Result<()> {
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    r.overlay.prepare(
        &gpu.device,
        &gpu.queue,
        &mut encoder,
        target.size_px(),
        1.0,
        ui_fn,
    )?;
    {
        let mut pass = target.begin_pass(&mut encoder, clear).forget_lifetime();
        paint(r, &mut pass);
        r.overlay.paint(&mut pass);
    }
    gpu.queue.submit([encoder.finish()]);
    Ok(())
}

/// Uploads the axes lines of `view` (see `render::axes_lines`) into the grid and frame
/// renderers; the text is drawn by `draw_axes_text` in the overlay.
fn prepare_axes(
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

const LIGHT_BG: Rgba = [1.0, 1.0, 1.0, 1.0];
const DARK_BG: Rgba = [0.07, 0.075, 0.09, 1.0];

// (a) ---------------------------------------------------------------------------------------

/// A sine polyline, a 10^6-vertex chirp, 10^6 noisy samples in two clouds and a few
/// per-point-coloured markers, with axes in SI units.
struct PlotScene {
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
    fn new() -> Self {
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
}

impl PlotScene {
    fn axes() -> AxesSpec<'static> {
        AxesSpec {
            title: "10^6 points, a 10^6-vertex chirp and y = A sin(2π·30 Hz·t)",
            x_label: "time t [s]",
            y_label: "displacement y1 [m]",
            x_scale: AxisScale::Linear,
            y_scale: AxisScale::Linear,
            style: AxesStyle::light(),
            title_room_pt: None,
            key_room_pt: 0.0,
        }
    }
}

impl Scene for PlotScene {
    fn name(&self) -> &'static str {
        "a_lines_points"
    }

    fn prepare(&mut self, r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<()> {
        let view = PlotView::new(
            Viewport::new(plot_rect(size_px, 1.0), size_px),
            [0.0, DURATION_S],
            [-1.6 * AMPLITUDE_M, 1.6 * AMPLITUDE_M],
        );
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

    fn draw(
        &mut self,
        r: &mut Renderers,
        gpu: &GpuContext,
        target: &OffscreenTarget,
    ) -> Result<()> {
        let view = self.view.context("scene not prepared")?;
        let spec = Self::axes();
        render_frame(
            r,
            gpu,
            target,
            LIGHT_BG,
            |r, pass| {
                r.grid.paint(pass);
                r.points.paint(pass);
                r.lines.paint(pass);
                r.markers.paint(pass);
                r.frame.paint(pass);
            },
            |ui| draw_axes_text(ui, &view, &spec),
        )
    }
}

// (b) ---------------------------------------------------------------------------------------

/// Synthetic waterfall: amplitude spectra of a resonant system excited at the first three
/// mesh-frequency harmonics, one spectrum per speed (order lines crossing a resonance).
struct WaterfallScene {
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
    fn new() -> Self {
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

    fn draw(
        &mut self,
        r: &mut Renderers,
        gpu: &GpuContext,
        target: &OffscreenTarget,
    ) -> Result<()> {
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
        render_frame(
            r,
            gpu,
            target,
            DARK_BG,
            |r, pass| r.surface.paint(pass),
            |ui| draw_axes_3d(ui, &camera, &viewport, &spec),
        )
    }
}

// Baseline ------------------------------------------------------------------------------------

/// Fixed costs: clear, resolve and readback, with no axes, egui axes, or GPU-line axes
/// with egui text.
struct BaselineScene {
    axes: BaselineAxes,
}

#[derive(Clone, Copy, PartialEq)]
enum BaselineAxes {
    None,
    /// `draw_axes`: everything with egui.
    Egui,
    /// `axes_lines` with the line renderer + `draw_axes_text`.
    Gpu,
}

impl BaselineScene {
    fn view(size_px: [u32; 2]) -> PlotView {
        PlotView::new(
            Viewport::new(plot_rect(size_px, 1.0), size_px),
            [0.0, 1.0],
            [0.0, 1.0],
        )
    }

    fn spec() -> AxesSpec<'static> {
        AxesSpec {
            title: "Baseline",
            x_label: "x",
            y_label: "y",
            x_scale: AxisScale::Linear,
            y_scale: AxisScale::Linear,
            style: AxesStyle::light(),
            title_room_pt: None,
            key_room_pt: 0.0,
        }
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

    fn draw(
        &mut self,
        r: &mut Renderers,
        gpu: &GpuContext,
        target: &OffscreenTarget,
    ) -> Result<()> {
        let (view, spec, axes) = (Self::view(target.size_px()), Self::spec(), self.axes);
        render_frame(
            r,
            gpu,
            target,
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

// (c) ---------------------------------------------------------------------------------------

/// The gear pair z1 = 50, z2 = 75, m = 0.8 mm, α = 20°: full view or zoom on the mesh.
struct GearScene {
    pair: GearPair,
    pose: GearPose,
    zoom: bool,
    view: Option<PlotView>,
}

impl GearScene {
    fn new(zoom: bool) -> Self {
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
}

impl GearScene {
    fn axes(&self) -> AxesSpec<'static> {
        AxesSpec {
            title: if self.zoom {
                "Mesh zone: involute teeth, line of action and contact points"
            } else {
                "Gear pair z1 = 50, z2 = 75, m = 0.8 mm, α = 20°"
            },
            x_label: "x [m]",
            y_label: "y [m]",
            x_scale: AxisScale::Linear,
            y_scale: AxisScale::Linear,
            style: AxesStyle {
                grid: None,
                ..AxesStyle::light()
            },
            title_room_pt: None,
            key_room_pt: 0.0,
        }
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
        let viewport = Viewport::new(plot_rect(size_px, 1.0), size_px);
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

    fn draw(
        &mut self,
        r: &mut Renderers,
        gpu: &GpuContext,
        target: &OffscreenTarget,
    ) -> Result<()> {
        let view = self.view.context("scene not prepared")?;
        let spec = self.axes();
        render_frame(
            r,
            gpu,
            target,
            LIGHT_BG,
            |r, pass| {
                r.gears.paint(pass);
                r.frame.paint(pass);
            },
            |ui| draw_axes_text(ui, &view, &spec),
        )
    }
}

// -------------------------------------------------------------------------------------------

/// Checks of the helpers and of pixel orientation/colour on a tiny target (density path
/// with per-point colours, a line); fails the run when something is off.
fn self_check(gpu: &GpuContext) -> Result<()> {
    use anyhow::ensure;
    for (v, step, want) in [
        (1e-5, 1e-5, "1e-5"),
        (2.5e-5, 5e-6, "2.5e-5"),
        (-2e-5, 1e-5, "-2e-5"),
        (0.02, 0.01, "0.02"),
        (-0.0, 0.01, "0"),
        (2000.0, 1000.0, "2000"),
        (1.5e6, 5e5, "1.5e6"),
    ] {
        let got = format_tick(v, step);
        ensure!(got == want, "format_tick({v}, {step}) = {got}, want {want}");
    }
    let ticks = nice_ticks(0.0, 0.1, 5);
    ensure!(
        ticks.len() == 6 && (ticks[1] - 0.02).abs() < 1e-12,
        "nice_ticks(0, 0.1, 5) = {ticks:?}"
    );
    // Involute outline: star-shaped (non-decreasing polar angle), between root and tip.
    let gear = GearGeometry {
        teeth: 50,
        module_m: 0.8e-3,
        pressure_angle_rad: 20f64.to_radians(),
    };
    let outline = gear.outline_m(8);
    let mut last = f64::NEG_INFINITY;
    for p in &outline {
        let mut a = p[1].atan2(p[0]);
        while a < last - 1e-9 {
            a += std::f64::consts::TAU;
        }
        ensure!(a >= last - 1e-9, "gear outline not star-shaped at {p:?}");
        let r = p[0].hypot(p[1]);
        ensure!(
            r >= gear.root_radius_m() - 1e-12 && r <= gear.tip_radius_m() + 1e-12,
            "outline radius {r} outside root..tip"
        );
        last = a;
    }

    // Pixels: data [-1, 1]², red points in the top-left quadrant, blue in the bottom-right,
    // a green line at y = −0.5 (data), on a 64×64 single-sample target.
    let size = [64, 64];
    let target = OffscreenTarget::new(gpu, size, 1)?;
    for cpu_splat in [true, false] {
        let format = target.format();
        let mut points = PointRenderer::new(&gpu.device, format)?;
        points.set_density_threshold(0);
        points.set_cpu_splat(cpu_splat);
        let mut lines = LineRenderer::new(&gpu.device, format)?;
        let view = PlotView::new(Viewport::full(size), [-1.0, 1.0], [-1.0, 1.0]);
        let mut pts = Vec::new();
        let mut cols = Vec::new();
        for i in 0..400 {
            let u = -0.9 + 0.8 * f32::from(i as u16 % 20) / 19.0;
            let v = 0.1 + 0.8 * f32::from(i as u16 / 20) / 19.0;
            pts.push([u, v]);
            cols.push([255, 0, 0, 255]);
            pts.push([-u, -v]);
            cols.push([0, 0, 255, 255]);
        }
        points.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[PointCloud {
                points: &pts,
                colors: PointColors::PerPoint(&cols),
                diameter_px: 3.0,
            }],
        )?;
        ensure!(points.uses_density(), "density path not taken");
        lines.prepare(
            &gpu.device,
            &gpu.queue,
            &view,
            &[Polyline {
                points: &[[-1.0, -0.5], [1.0, -0.5]],
                color: [0.0, 1.0, 0.0, 1.0],
                width_px: 3.0,
            }],
        )?;
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = target.begin_pass(&mut encoder, [1.0, 1.0, 1.0, 1.0]);
            points.paint(&mut pass);
            lines.paint(&mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
        let img = target.read_rgba(gpu)?;
        let px = |x: u32, y: u32| img.get_pixel(x, y).0;
        let (tl, br, line, bg) = (px(16, 16), px(47, 40), px(5, 48), px(48, 16));
        ensure!(
            tl[0] > 200 && tl[2] < 60,
            "top-left should be red (y up), got {tl:?} (cpu splat {cpu_splat})"
        );
        ensure!(
            br[2] > 200 && br[0] < 60,
            "bottom-right should be blue, got {br:?}"
        );
        ensure!(
            line[1] > 200 && line[0] < 60,
            "line at y = −0.5 should be green at row 48, got {line:?}"
        );
        ensure!(
            bg == [255, 255, 255, 255],
            "empty quadrant should be background, got {bg:?}"
        );
    }
    Ok(())
}

struct Timing {
    prepare_ms: f64,
    first_ms: f64,
    median_ms: f64,
    min_ms: f64,
}

/// Prepares the scene for the target (waiting for the GPU work it submits), renders a first
/// frame (shader JIT on software adapters) and `TIMED_FRAMES` timed frames, each including
/// the readback; optionally saves the last frame as a PNG.
fn run_scene(
    scene: &mut dyn Scene,
    r: &mut Renderers,
    gpu: &GpuContext,
    target: &OffscreenTarget,
    save_as: Option<&Path>,
) -> Result<Timing> {
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    let t0 = Instant::now();
    scene.prepare(r, gpu, target.size_px())?;
    gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
    let prepare_ms = ms(t0);

    let t1 = Instant::now();
    scene.draw(r, gpu, target)?;
    let mut img = target.read_rgba(gpu)?;
    let first_ms = ms(t1);

    let mut times = Vec::with_capacity(TIMED_FRAMES);
    for _ in 0..TIMED_FRAMES {
        let t = Instant::now();
        scene.draw(r, gpu, target)?;
        img = target.read_rgba(gpu)?;
        times.push(ms(t));
    }
    times.sort_by(f64::total_cmp);

    if let Some(path) = save_as {
        std::fs::write(path, encode_png(&img)?)?;
        println!("  wrote {}", path.display());
    }
    Ok(Timing {
        prepare_ms,
        first_ms,
        median_ms: times[times.len() / 2],
        min_ms: times[0],
    })
}

fn main() -> Result<()> {
    let t_init = Instant::now();
    let gpu = GpuContext::new_headless()?;
    println!("adapter: {}", gpu.adapter_info());
    println!(
        "device ready in {:.0} ms",
        t_init.elapsed().as_secs_f64() * 1e3
    );
    std::fs::create_dir_all(OUT_DIR).with_context(|| format!("creating {OUT_DIR}"))?;
    self_check(&gpu)?;
    println!("self-check passed (tick labels, involute outline, pixel orientation and colours)");

    let mut scenes: Vec<Box<dyn Scene>> = vec![
        Box::new(BaselineScene {
            axes: BaselineAxes::None,
        }),
        Box::new(BaselineScene {
            axes: BaselineAxes::Egui,
        }),
        Box::new(BaselineScene {
            axes: BaselineAxes::Gpu,
        }),
        Box::new(PlotScene::new()),
        Box::new(WaterfallScene::new()),
        Box::new(GearScene::new(false)),
        Box::new(GearScene::new(true)),
    ];
    // PNGs come from the 4× MSAA run; the 1× run shows what MSAA costs on this adapter.
    for (run, max_samples) in [4, 1].into_iter().enumerate() {
        let small = OffscreenTarget::new(&gpu, [800, 500], max_samples)?;
        let large = OffscreenTarget::new(&gpu, [1280, 800], max_samples)?;
        let format = small.format();
        let t = Instant::now();
        let mut r = Renderers {
            lines: LineRenderer::new(&gpu.device, format)?,
            points: PointRenderer::new(&gpu.device, format)?,
            markers: PointRenderer::new(&gpu.device, format)?,
            grid: LineRenderer::new(&gpu.device, format)?,
            frame: LineRenderer::new(&gpu.device, format)?,
            surface: SurfaceRenderer::new(&gpu.device, format)?,
            gears: GearRenderer::new(&gpu.device, format)?,
            overlay: Overlay::new(&gpu.device, format),
        };
        println!(
            "\n{:?}, {}× MSAA, depth {:?}; renderers created in {:.0} ms; frame = render + readback, {TIMED_FRAMES} frames",
            format.color,
            format.sample_count,
            format.depth,
            t.elapsed().as_secs_f64() * 1e3
        );
        println!(
            "{:<20} {:>10} {:>13} {:>15} {:>14} {:>11}",
            "scene", "size", "prepare [ms]", "1st frame [ms]", "median [ms]", "min [ms]"
        );
        for scene in &mut scenes {
            for (target, save) in [(&small, true), (&large, false)] {
                // 4× MSAA images in OUT_DIR, the 1× ones beside them for comparison.
                let suffix = if run == 0 { "" } else { "_msaa1" };
                let path = Path::new(OUT_DIR).join(format!("{}{suffix}.png", scene.name()));
                let save = save && !scene.name().starts_with("baseline");
                let t = run_scene(
                    scene.as_mut(),
                    &mut r,
                    &gpu,
                    target,
                    save.then_some(path.as_path()),
                )?;
                let [w, h] = target.size_px();
                println!(
                    "{:<20} {:>10} {:>13.1} {:>15.1} {:>14.1} {:>11.1}",
                    scene.name(),
                    format!("{w}×{h}"),
                    t.prepare_ms,
                    t.first_ms,
                    t.median_ms,
                    t.min_ms
                );
                if scene.name() == "a_lines_points" {
                    let ms = time_point_zoom(&mut r, &gpu, [w, h])?;
                    println!("  └ zoom of the 10^6 points (PointRenderer::set_view): {ms:.1} ms");
                }
            }
        }
    }
    Ok(())
}

/// Time of a pan/zoom of the 10^6-point cloud: `set_view` re-splats on the GPU.
fn time_point_zoom(r: &mut Renderers, gpu: &GpuContext, size_px: [u32; 2]) -> Result<f64> {
    let t = Instant::now();
    for k in 0..TIMED_FRAMES {
        let zoom = 1.0 + 0.1 * k as f64;
        let view = PlotView::new(
            Viewport::new(plot_rect(size_px, 1.0), size_px),
            [0.0, DURATION_S / zoom],
            [-1.6 * AMPLITUDE_M / zoom, 1.6 * AMPLITUDE_M / zoom],
        );
        r.points.set_view(&gpu.device, &gpu.queue, &view)?;
        gpu.device.poll(wgpu::PollType::wait_indefinitely())?;
    }
    Ok(t.elapsed().as_secs_f64() * 1e3 / TIMED_FRAMES as f64)
}
