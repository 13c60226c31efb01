//! The window: winit 0.30 [`ApplicationHandler`], a wgpu surface, egui-winit + egui-wgpu for
//! the panels, and the views rendered offscreen by [`SceneRenderer`] into textures that egui
//! shows. A view is re-rendered only when its data changed, at most every
//! [`VIEW_MIN_INTERVAL`], and within a per-frame budget, so frames stay cheap on a software
//! adapter.

use super::export;
use super::live::{Command, LiveSim, Snapshot};
use super::scenes;
use super::state::{
    fresh_export_set, fresh_path, is_bool_key, param_groups, param_text, parse_number, presets,
    save_params, save_state, script_export, AppState, ExportRequest, Layout, ScriptStep, SliderKey,
    SweepParam, ViewKind, DILATION_RANGE, EXAGGERATION_RANGE,
};
use super::sweep_worker::{sweep_threads, SweepJob, SweepOutcome, SweepStatus};
use crate::figures::scene::{render_scene, Scene, SceneRenderer};
use crate::params::Params;
use crate::render::{save_png_atomic, GpuContext, OffscreenTarget, OrbitCamera, PassFormat};
use crate::solver::Method;
use anyhow::{anyhow, Context as _, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

/// Options of `gearscope gui`.
#[derive(Debug, Clone, Default)]
pub struct GuiOptions {
    pub state: AppState,
    /// Where the window state is remembered (None: not remembered).
    pub state_file: Option<PathBuf>,
    /// Run this many frames, then exit.
    pub frames: Option<u64>,
    /// Save the whole window as PNG after the last frame.
    pub screenshot: Option<PathBuf>,
    pub script: Vec<ScriptStep>,
    pub bench: bool,
    /// Messages to show at start (e.g. a corrupt state file).
    pub messages: Vec<String>,
}

/// A view's data is re-rendered at most this often (the gear animation included).
const VIEW_MIN_INTERVAL: Duration = Duration::from_millis(100);
/// Offscreen rendering per frame stops once it took this long (the oldest views go first).
const VIEW_BUDGET: Duration = Duration::from_millis(14);
/// At most this many views are re-rendered per frame: on a software adapter the GPU work of a
/// view (not its CPU preparation) dominates the frame, and it lands in the frame's present.
const VIEWS_PER_FRAME: usize = 1;
/// How often a simulation thread that died is restarted before the app gives up on it.
const SIM_RESPAWNS: u32 = 3;
/// Frames are paced to at most ~60 per second (the simulation needs the CPU more).
const FRAME_INTERVAL: Duration = Duration::from_micros(16_600);

/// Runs the app until the window closes (or `--frames` are done). Returns the bench report
/// in `--bench-ui` mode.
pub fn run(opts: GuiOptions) -> Result<Option<String>> {
    let event_loop = EventLoop::new().context(
        "cannot open a window: no display (set DISPLAY or WAYLAND_DISPLAY, or run under xvfb-run)",
    )?;
    let mut app = App::new(opts)?;
    event_loop
        .run_app(&mut app)
        .context("the window's event loop failed")?;
    if let Some(e) = app.fatal.take() {
        return Err(e);
    }
    app.core.save_state();
    Ok(app.core.bench.report.take())
}

/// One view's offscreen target and what it last showed.
struct ViewSlot {
    kind: ViewKind,
    renderer: Option<SceneRenderer>,
    target: Option<OffscreenTarget>,
    texture: Option<egui::TextureId>,
    /// Size the layout asks for [px] and size of the target [px].
    want_px: [u32; 2],
    /// Top-left corner of the view in the window [px], where its target is copied.
    origin_px: [u32; 2],
    /// Laid out in this frame's UI pass (hidden or squeezed-out views are not copied).
    laid_out: bool,
    have_px: [u32; 2],
    /// What the texture shows: snapshot seq, generation and steadiness, and an extra key
    /// (camera, animation frame, sweep) that also forces a re-render.
    shown_seq: u64,
    shown_generation: u64,
    shown_steady: bool,
    shown_key: u64,
    last_render: Option<Instant>,
    last_render_ms: f64,
}

impl ViewSlot {
    fn new(kind: ViewKind) -> Self {
        ViewSlot {
            kind,
            renderer: None,
            target: None,
            texture: None,
            want_px: [0, 0],
            origin_px: [0, 0],
            laid_out: false,
            have_px: [0, 0],
            shown_seq: 0,
            shown_generation: u64::MAX,
            shown_steady: false,
            shown_key: u64::MAX,
            last_render: None,
            last_render_ms: 0.0,
        }
    }
}

/// Measurements of `--bench-ui`.
#[derive(Default)]
struct Bench {
    enabled: bool,
    phase: BenchPhase,
    phase_frames: u64,
    run_frames_ms: Vec<f64>,
    change_at: Option<Instant>,
    change_generation: u64,
    first_visible_ms: Option<f64>,
    steady_visible_ms: Option<f64>,
    steady_sim_s: Option<f64>,
    sweep_frames_ms: Vec<f64>,
    sweep_started: Option<Instant>,
    sweep_s: Option<f64>,
    /// Points done of all when the sweep phase ended (to tell a slow sweep from a stuck one).
    sweep_done: Option<(usize, usize)>,
    report: Option<String>,
}

#[derive(Default, Clone, Copy, PartialEq, Eq, Debug)]
enum BenchPhase {
    #[default]
    Warmup,
    Run,
    Change,
    Sweep,
    Done,
}

/// Everything but the window and the GPU: the UI reads and edits it.
struct Core {
    state: AppState,
    state_file: Option<PathBuf>,
    sim: LiveSim,
    /// Restarts of a simulation thread that died (see `keep_sim_alive`).
    sim_respawns: u32,
    generation: u64,
    snapshot: Option<Arc<Snapshot>>,
    paused: bool,
    views: Vec<ViewSlot>,
    /// Views are copied straight into the swapchain (no textured egui quads to rasterise);
    /// false where the surface cannot be a copy destination of the views' format.
    direct_views: bool,
    camera: OrbitCamera,
    camera_key: u64,
    anim_start: Instant,
    sweep_job: Option<SweepJob>,
    sweep_outcome: Option<Arc<SweepOutcome>>,
    /// The sweep before it (drawn under it when it swept the same parameter).
    sweep_previous: Option<Arc<SweepOutcome>>,
    sweep_key: u64,
    sweep_message: String,
    /// Typed text of the value fields (kept while a field is being edited).
    edits: HashMap<String, String>,
    /// The last error of each field, shown below it.
    field_errors: HashMap<String, String>,
    messages: Vec<String>,
    params_path_text: String,
    confirm_overwrite: Option<PathBuf>,
    /// Exports asked for, done after the UI pass with the GPU at hand.
    exports: Vec<ExportRequest>,
    frame: u64,
    frame_times_ms: Vec<f64>,
    bench: Bench,
}

impl Core {
    fn push_message(&mut self, m: impl Into<String>) {
        let m = m.into();
        eprintln!("gearscope: {m}");
        self.messages.push(m);
        if self.messages.len() > 6 {
            self.messages.remove(0);
        }
    }

    /// Sends the current parameters to the simulation (continuing from its state).
    fn apply_params(&mut self) {
        self.generation += 1;
        self.sim.send(Command::SetParams {
            params: self.state.params.clone(),
            omega: self.state.omega,
            generation: self.generation,
        });
    }

    /// Restarts the simulation thread (from rest) if it has died on a bug, at most
    /// [`SIM_RESPAWNS`] times, and says so; the views would otherwise freeze on its last picture.
    fn keep_sim_alive(&mut self) {
        if !self.sim.has_stopped() || self.sim_respawns >= SIM_RESPAWNS {
            return;
        }
        self.sim_respawns += 1;
        match LiveSim::spawn(
            self.state.params.clone(),
            self.state.omega,
            self.state.integrator(),
        ) {
            Ok(sim) => {
                self.sim = sim;
                self.push_message(
                    "the simulation thread stopped unexpectedly (details in the terminal); \
                     restarted it from rest",
                );
                self.restart();
            }
            Err(e) => self.push_message(format!("the simulation thread stopped: {e}")),
        }
        if self.sim_respawns == SIM_RESPAWNS && self.sim.has_stopped() {
            self.push_message("the simulation thread keeps stopping; not restarting it again");
        }
    }

    fn restart(&mut self) {
        self.generation += 1;
        self.sim.send(Command::Restart {
            generation: self.generation,
        });
    }

    fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        self.sim.send(if self.paused {
            Command::Pause
        } else {
            Command::Resume
        });
    }

    fn save_state(&mut self) {
        if let Some(path) = &self.state_file {
            if let Err(e) = save_state(path, &self.state) {
                eprintln!(
                    "gearscope: cannot save the window state to {}: {e}",
                    path.display()
                );
            }
        }
    }

    /// Applies `key=value` assignments (script, --set): parameters go to the simulation.
    fn apply_assignments(&mut self, list: &[String]) {
        let integrator_before = self.state.integrator();
        let (params_before, omega_before) = (self.state.params.clone(), self.state.omega);
        for a in list {
            // `sweep=start` starts the background sweep of the current sweep settings.
            if a.trim() == "sweep=start" {
                if self.start_sweep() {
                    eprintln!("gearscope gui: frame {}: started the sweep", self.frame);
                } else {
                    let why = self.sweep_message.clone();
                    self.push_message(format!("script: the sweep did not start: {why}"));
                }
                continue;
            }
            // `export=WHAT` writes an export, as its button would.
            if let Some(export) = script_export(a) {
                match export {
                    Ok(r) => {
                        self.exports.push(r);
                        eprintln!("gearscope gui: frame {}: {a}", self.frame);
                    }
                    Err(e) => self.push_message(format!("script: {e}")),
                }
                continue;
            }
            // `sim=pause` / `sim=play` pause or resume the simulation thread.
            if a.trim() == "sim=pause" || a.trim() == "sim=play" {
                if self.paused != (a.trim() == "sim=pause") {
                    self.toggle_pause();
                }
                eprintln!("gearscope gui: frame {}: {a}", self.frame);
                continue;
            }
            match self.state.apply_assignment(a) {
                Ok(()) => eprintln!("gearscope gui: frame {}: applied {a}", self.frame),
                Err(e) => self.push_message(format!("script: {e}")),
            }
        }
        // Only what the simulation runs restarts its analysis (not sweep or export settings).
        let integrator = self.state.integrator();
        if integrator != integrator_before {
            self.generation += 1;
            self.sim.send(Command::SetIntegrator {
                settings: integrator,
                generation: self.generation,
            });
        }
        if self.state.params != params_before || self.state.omega != omega_before {
            self.apply_params();
        }
    }

    /// Starts the background sweep of the current settings; false (and why, in the sweep
    /// message) when they are invalid or no thread could be started.
    fn start_sweep(&mut self) -> bool {
        if let Err(e) = self.state.sweep.validate() {
            self.sweep_message = e.to_string();
            return false;
        }
        let s = &self.state.sweep;
        let mut spec = crate::sweep::SweepSpec::omega_default(s.from, s.to, s.points);
        spec.param = s.param.key().into();
        spec.omega = self.state.omega;
        spec.t_min = s.t_min_s;
        spec.down = s.down;
        spec.continue_state = s.continue_state;
        spec.integrator = self.state.integrator();
        spec.waterfall_signals = vec![crate::sim::Signal::Delta];
        match SweepJob::start(self.state.params.clone(), spec, sweep_threads()) {
            Ok(job) => {
                self.sweep_job = Some(job);
                self.sweep_message = "running…".into();
                true
            }
            Err(e) => {
                self.sweep_message = format!("cannot start the sweep thread: {e}");
                false
            }
        }
    }

    fn poll_sweep(&mut self) {
        let Some(job) = &self.sweep_job else { return };
        match job.take_status() {
            SweepStatus::Running { .. } => {}
            SweepStatus::Finished(o) => {
                self.sweep_message = format!("{} points in {:.1} s", o.points.len(), o.elapsed_s);
                self.sweep_previous = self.sweep_outcome.replace(o);
                self.sweep_key += 1;
                self.sweep_job = None;
            }
            SweepStatus::Cancelled => {
                self.sweep_message = "cancelled".into();
                self.sweep_job = None;
            }
            SweepStatus::Failed(e) => {
                self.sweep_message = format!("failed: {e}");
                self.sweep_job = None;
            }
        }
    }
}

struct Gfx {
    window: Arc<Window>,
    gpu: GpuContext,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    can_read_back: bool,
    /// The swapchain accepts copies of view targets (see `Core::direct_views`).
    direct_views: bool,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    export_renderer: Option<SceneRenderer>,
}

struct App {
    gfx: Option<Gfx>,
    core: Core,
    opts: GuiOptions,
    fatal: Option<anyhow::Error>,
    next_frame_at: Instant,
}

impl App {
    fn new(opts: GuiOptions) -> Result<App> {
        let state = opts.state.clone();
        let sim = LiveSim::spawn(state.params.clone(), state.omega, state.integrator())
            .context("cannot start the simulation thread")?;
        let params_path_text = state
            .last_params_file
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "params.toml".into());
        let mut core = Core {
            state,
            state_file: opts.state_file.clone(),
            sim,
            sim_respawns: 0,
            generation: 0,
            snapshot: None,
            paused: false,
            views: ViewKind::ALL.into_iter().map(ViewSlot::new).collect(),
            direct_views: false,
            camera: scenes::default_waterfall_camera(),
            camera_key: 0,
            anim_start: Instant::now(),
            sweep_job: None,
            sweep_outcome: None,
            sweep_previous: None,
            sweep_key: 0,
            sweep_message: String::new(),
            edits: HashMap::new(),
            field_errors: HashMap::new(),
            messages: Vec::new(),
            params_path_text,
            confirm_overwrite: None,
            exports: Vec::new(),
            frame: 0,
            frame_times_ms: Vec::new(),
            bench: Bench {
                enabled: opts.bench,
                ..Bench::default()
            },
        };
        for m in &opts.messages {
            core.push_message(m.clone());
        }

        Ok(App {
            gfx: None,
            core,
            opts,
            fatal: None,
            next_frame_at: Instant::now(),
        })
    }

    fn init_gfx(&mut self, event_loop: &ActiveEventLoop) -> Result<Gfx> {
        let [w, h] = self.core.state.layout.window_size_px;
        let attrs = Window::default_attributes()
            .with_title("gearscope: spur-gear pair dynamics")
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .context("cannot create the window")?,
        );
        // GL needs the display handle at instance creation; Vulkan does not mind it.
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create a wgpu surface for the window")?;
        let gpu = pollster::block_on(GpuContext::from_instance(instance, Some(&surface)))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui blends in gamma space: a non-sRGB swapchain format shows its colours right.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| anyhow!("the adapter cannot present to this window"))?;
        let can_read_back = caps.usages.contains(wgpu::TextureUsages::COPY_SRC)
            && matches!(
                format,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
            );
        // Views rendered in the swapchain's own format are copied into it: on a software
        // rasteriser a copy costs a fraction of drawing the same pixels as textured quads.
        let direct_views = std::env::var_os("GEARSCOPE_EGUI_VIEWS").is_none()
            && caps.usages.contains(wgpu::TextureUsages::COPY_DST)
            && matches!(
                format,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
            );
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | if can_read_back {
                    wgpu::TextureUsages::COPY_SRC
                } else {
                    wgpu::TextureUsages::empty()
                }
                | if direct_views {
                    wgpu::TextureUsages::COPY_DST
                } else {
                    wgpu::TextureUsages::empty()
                },
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoNoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        surface.configure(&gpu.device, &config);
        let egui_ctx = egui::Context::default();
        egui_ctx.set_visuals(egui::Visuals::light());
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(max_side),
        );
        let egui_renderer = egui_wgpu::Renderer::new(
            &gpu.device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: false,
                predictable_texture_filtering: false,
            },
        );
        eprintln!(
            "gearscope gui: adapter {} · surface {:?} {}×{}",
            gpu.adapter_info(),
            format,
            config.width,
            config.height
        );
        Ok(Gfx {
            window,
            gpu,
            surface,
            config,
            can_read_back,
            direct_views,
            egui_ctx,
            egui_state,
            egui_renderer,
            export_renderer: None,
        })
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let frame_start = Instant::now();
        let Some(gfx) = self.gfx.as_mut() else {
            return Ok(());
        };
        let core = &mut self.core;
        core.keep_sim_alive();
        if let Some(s) = core.sim.try_latest() {
            core.snapshot = Some(s);
        }
        core.poll_sweep();
        let frame_no = core.frame;
        let due: Vec<ScriptStep> = self
            .opts
            .script
            .iter()
            .filter(|s| s.frame == frame_no)
            .cloned()
            .collect();
        for step in due {
            core.apply_assignments(&step.assignments);
        }
        bench_before_frame(core);

        let raw = gfx.egui_state.take_egui_input(&gfx.window);
        let ctx = gfx.egui_ctx.clone();
        let mut output = ctx.run_ui(raw, |ui| ui_root(core, ui));
        gfx.egui_state
            .handle_platform_output(&gfx.window, std::mem::take(&mut output.platform_output));

        let t_ui = frame_start.elapsed();
        render_views(gfx, core)?;
        if std::env::var_os("GEARSCOPE_FRAME_PROFILE").is_some() {
            // Profiling only: separate the views' GPU time from the window pass.
            let _ = gfx.gpu.device.poll(wgpu::PollType::wait_indefinitely());
        }
        let t_views = frame_start.elapsed();
        process_exports(gfx, core);

        // egui's own pass into the swapchain.
        let surface_texture = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                // Deltas must still be applied (dropping them asserts in debug builds).
                for (id, deltas) in output.textures_delta.set.drain() {
                    for d in &deltas {
                        gfx.egui_renderer
                            .update_texture(&gfx.gpu.device, &gfx.gpu.queue, id, d);
                    }
                }
                return Ok(());
            }
            _ => {
                for (id, deltas) in output.textures_delta.set.drain() {
                    for d in &deltas {
                        gfx.egui_renderer
                            .update_texture(&gfx.gpu.device, &gfx.gpu.queue, id, d);
                    }
                }
                return Ok(());
            }
        };
        let t_acquired = frame_start.elapsed();
        let (dev, queue) = (&gfx.gpu.device, &gfx.gpu.queue);
        for (id, deltas) in output.textures_delta.set.drain() {
            for d in &deltas {
                gfx.egui_renderer.update_texture(dev, queue, id, d);
            }
        }
        let primitives =
            ctx.tessellate(std::mem::take(&mut output.shapes), output.pixels_per_point);
        if std::env::var_os("GEARSCOPE_FRAME_PROFILE").is_some() {
            let verts: usize = primitives
                .iter()
                .map(|p| match &p.primitive {
                    egui::epaint::Primitive::Mesh(m) => m.vertices.len(),
                    _ => 0,
                })
                .sum();
            let area: f32 = primitives
                .iter()
                .map(|p| match &p.primitive {
                    egui::epaint::Primitive::Mesh(m) => m
                        .indices
                        .chunks_exact(3)
                        .map(|t| {
                            let [a, b, c] = [0, 1, 2].map(|k| m.vertices[t[k] as usize].pos);
                            ((b - a).x * (c - a).y - (b - a).y * (c - a).x).abs() * 0.5
                        })
                        .sum::<f32>(),
                    _ => 0.0,
                })
                .sum();
            eprintln!(
                "egui: {} primitives, {verts} vertices, triangle area {:.0} pt²",
                primitives.len(),
                area
            );
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [gfx.config.width, gfx.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        let mut encoder = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("egui frame"),
        });
        let user_cmds =
            gfx.egui_renderer
                .update_buffers(dev, queue, &mut encoder, &primitives, &screen);
        let view = surface_texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let egui_load = if gfx.direct_views {
            clear_and_copy_views(
                &mut encoder,
                &view,
                &surface_texture.texture,
                &self.core.views,
                ctx.global_style().visuals.panel_fill,
            );
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(wgpu::Color::WHITE)
        };
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: egui_load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            gfx.egui_renderer.render(&mut pass, &primitives, &screen);
        }
        let last_frame = self.opts.frames.is_some_and(|n| frame_no + 1 >= n);
        let readback = if last_frame && self.opts.screenshot.is_some() {
            Some(copy_surface(
                dev,
                &mut encoder,
                &surface_texture.texture,
                gfx.can_read_back,
            )?)
        } else {
            None
        };
        let t_encoded = frame_start.elapsed();
        queue.submit(user_cmds.into_iter().chain([encoder.finish()]));
        let t_submitted = frame_start.elapsed();
        queue.present(surface_texture);
        let t_presented = frame_start.elapsed();
        for id in &output.textures_delta.free {
            gfx.egui_renderer.free_texture(id);
        }
        // Waiting here keeps the GPU queue from running ahead of the UI (latency) and makes
        // the frame time honest on a software adapter.
        let _ = dev.poll(wgpu::PollType::wait_indefinitely());
        if let (Some(rb), Some(path)) = (readback, &self.opts.screenshot) {
            let img = rb.finish(&gfx.gpu)?;
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            save_png_atomic(&img, path)?;
            eprintln!(
                "gearscope gui: screenshot {}×{} -> {}",
                img.width(),
                img.height(),
                path.display()
            );
        }
        let frame_ms = frame_start.elapsed().as_secs_f64() * 1e3;
        if std::env::var_os("GEARSCOPE_FRAME_PROFILE").is_some() {
            eprintln!(
                "frame {frame_no}: ui {:.1} ms, views {:.1} ms, acquire {:.1} encode {:.1} submit {:.1} present {:.1}, paint {:.1} ms [{}]",
                t_ui.as_secs_f64() * 1e3,
                (t_views - t_ui).as_secs_f64() * 1e3,
                (t_acquired - t_views).as_secs_f64() * 1e3,
                (t_encoded - t_acquired).as_secs_f64() * 1e3,
                (t_submitted - t_encoded).as_secs_f64() * 1e3,
                (t_presented - t_submitted).as_secs_f64() * 1e3,
                frame_ms - t_views.as_secs_f64() * 1e3,
                self.core
                    .views
                    .iter()
                    .map(|v| format!("{:.0}", v.last_render_ms))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        core_after_frame(&mut self.core, frame_ms);
        self.core.frame += 1;
        if self.opts.frames.is_some_and(|n| self.core.frame >= n)
            || self.core.bench.phase == BenchPhase::Done
        {
            self.core.state.layout.window_size_px = [gfx.config.width, gfx.config.height];
            event_loop.exit();
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match self.init_gfx(event_loop) {
            Ok(g) => {
                g.window.request_redraw();
                self.core.direct_views = g.direct_views;
                self.gfx = Some(g);
            }
            Err(e) => {
                self.fatal = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let _ = gfx.egui_state.on_window_event(&gfx.window, &event);
        match event {
            WindowEvent::CloseRequested => {
                let s = gfx.window.inner_size();
                self.core.state.layout.window_size_px = [s.width, s.height];
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    gfx.config.width = size.width;
                    gfx.config.height = size.height;
                    gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                    self.core.state.layout.window_size_px = [size.width, size.height];
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame(event_loop) {
                    self.fatal = Some(e);
                    event_loop.exit();
                    return;
                }
                self.next_frame_at = Instant::now() + FRAME_INTERVAL;
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gfx) = self.gfx.as_ref() else { return };
        // The simulation runs continuously: keep drawing, paced.
        let now = Instant::now();
        if now >= self.next_frame_at {
            gfx.window.request_redraw();
            event_loop.set_control_flow(ControlFlow::Poll);
        } else {
            event_loop.set_control_flow(ControlFlow::WaitUntil(self.next_frame_at));
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.core.save_state();
    }
}

// --- screenshot readback ----------------------------------------------------------------------

struct Readback {
    buffer: wgpu::Buffer,
    size: [u32; 2],
    padded_row: u32,
    bgra: bool,
}

fn copy_surface(
    dev: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    can_read_back: bool,
) -> Result<Readback> {
    if !can_read_back {
        return Err(anyhow!(
            "this surface cannot be read back (no COPY_SRC usage or an unusual format); \
             export the views with the Export buttons instead"
        ));
    }
    let (w, h) = (texture.width(), texture.height());
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let padded_row = (w * 4).div_ceil(align) * align;
    let buffer = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("screenshot"),
        size: u64::from(padded_row) * u64::from(h),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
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
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    Ok(Readback {
        buffer,
        size: [w, h],
        padded_row,
        bgra: texture.format() == wgpu::TextureFormat::Bgra8Unorm,
    })
}

impl Readback {
    fn finish(self, gpu: &GpuContext) -> Result<image::RgbaImage> {
        let (tx, rx) = std::sync::mpsc::channel();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("waiting for the screenshot: {e}"))?;
        rx.recv()
            .map_err(|_| anyhow!("the screenshot readback was dropped"))?
            .map_err(|e| anyhow!("mapping the screenshot: {e}"))?;
        let [w, h] = self.size;
        let row = (w * 4) as usize;
        let mut pixels = Vec::with_capacity(row * h as usize);
        {
            let mapped = self
                .buffer
                .get_mapped_range(..)
                .map_err(|e| anyhow!("reading the screenshot: {e}"))?;
            for r in mapped.chunks_exact(self.padded_row as usize) {
                pixels.extend_from_slice(&r[..row]);
            }
        }
        self.buffer.unmap();
        for px in pixels.chunks_exact_mut(4) {
            if self.bgra {
                px.swap(0, 2);
            }
            // The window is opaque whatever alpha the swapchain holds.
            px[3] = 255;
        }
        image::RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| anyhow!("the screenshot of {w}×{h} px has the wrong length"))
    }
}

// --- views ------------------------------------------------------------------------------------

/// A key of everything besides the snapshot that a view's picture depends on.
fn view_key(core: &Core, kind: ViewKind) -> u64 {
    match kind {
        ViewKind::Gears => {
            // The animation advances with wall time: a new frame of it per render interval.
            let t = core.anim_start.elapsed().as_secs_f64();
            (t / VIEW_MIN_INTERVAL.as_secs_f64()) as u64
                ^ (core.state.exaggeration.to_bits().rotate_left(7))
                ^ (core.state.time_dilation.to_bits().rotate_left(13))
        }
        ViewKind::Waterfall => core.camera_key,
        ViewKind::Bifurcation => {
            core.sweep_key * 1_000_003
                + core.sweep_job.as_ref().map_or(0, |j| {
                    // Progress, and the points published so far (they lag the counter).
                    let shown = j.partial().map_or(0, |o| o.points.len() as u64);
                    (j.progress().0 as u64 + 1) * 1009 + shown
                })
        }
        _ => 0,
    }
}

/// Whether the view shows data of the snapshot (the bifurcation shows the sweep).
fn depends_on_snapshot(kind: ViewKind) -> bool {
    !matches!(kind, ViewKind::Bifurcation | ViewKind::Waterfall)
}

/// The scene of one view drawn at `size_px` (its aspect decides the phase portraits' layout).
fn build_view_scene(
    core: &Core,
    kind: ViewKind,
    snap: Option<&Snapshot>,
    size_px: [f32; 2],
) -> Option<Scene> {
    let aspect = size_px[0] / size_px[1].max(1.0);
    match kind {
        ViewKind::Bifurcation => {
            let progress = core.sweep_job.as_ref().map(|j| j.progress());
            // While a sweep runs, the points it has finished (none yet: a progress message)
            // over the last sweep; else the last sweep over the one before.
            let running = core.sweep_job.as_ref().map(|j| j.partial());
            let (shown, previous) = match &running {
                Some(partial) => (partial.as_deref(), core.sweep_outcome.as_deref()),
                None => (
                    core.sweep_outcome.as_deref(),
                    core.sweep_previous.as_deref(),
                ),
            };
            Some(scenes::bifurcation_scene(shown, previous, progress, aspect))
        }
        ViewKind::Waterfall => {
            let rows = snap.map(|s| s.waterfall.clone()).unwrap_or_default();
            Some(scenes::waterfall_scene(&rows, core.camera))
        }
        _ => {
            let s = snap?;
            Some(match kind {
                ViewKind::Gears => {
                    let t = core.anim_start.elapsed().as_secs_f64();
                    let smp = scenes::animation_sample(s, t, core.state.time_dilation);
                    scenes::gears_scene(s, smp, core.state.exaggeration, core.state.time_dilation)
                }
                ViewKind::Delta => scenes::delta_scene(s),
                ViewKind::Phase => scenes::phase_scene(s, aspect),
                ViewKind::Spectrum => scenes::spectrum_scene(s),
                _ => return None,
            })
        }
    }
}

/// Renders the stale views (oldest first) within [`VIEW_BUDGET`].
fn render_views(gfx: &mut Gfx, core: &mut Core) -> Result<()> {
    let snap = core.snapshot.clone();
    let now = Instant::now();
    let visible = core.state.visible_views();
    let mut stale: Vec<usize> = Vec::new();
    for kind in &visible {
        let i = kind.index();
        let key = view_key(core, *kind);
        let slot = &core.views[i];
        if slot.want_px[0] < 16 || slot.want_px[1] < 16 {
            continue;
        }
        let resized = slot.want_px != slot.have_px;
        let data_changed =
            depends_on_snapshot(*kind) && snap.as_ref().is_some_and(|s| s.seq != slot.shown_seq);
        let waterfall_changed = *kind == ViewKind::Waterfall
            && snap
                .as_ref()
                .is_some_and(|s| Arc::as_ptr(&s.waterfall) as u64 != slot.shown_seq);
        let key_changed = key != slot.shown_key;
        let too_soon = slot
            .last_render
            .is_some_and(|t| now.duration_since(t) < VIEW_MIN_INTERVAL);
        // A parameter change shows at once; ordinary data updates at most every interval.
        let new_generation = depends_on_snapshot(*kind)
            && snap
                .as_ref()
                .is_some_and(|s| s.generation != slot.shown_generation);
        if resized
            || new_generation
            || ((data_changed || waterfall_changed || key_changed) && !too_soon)
        {
            stale.push(i);
        }
    }
    // Views still showing an older parameter generation first, then the oldest.
    let generation = snap.as_ref().map_or(u64::MAX, |s| s.generation);
    // δ(t) shows a change first, then the gears and the spectrum.
    let urgency = |k: ViewKind| match k {
        ViewKind::Delta => 0,
        ViewKind::Gears => 1,
        ViewKind::Spectrum => 2,
        _ => 3,
    };
    stale.sort_by_key(|&i| {
        let v = &core.views[i];
        let current = v.shown_generation == generation;
        (
            current,
            if current { 0 } else { urgency(v.kind) },
            v.last_render,
        )
    });
    let budget_start = Instant::now();
    for i in stale.into_iter().take(VIEWS_PER_FRAME) {
        if budget_start.elapsed() > VIEW_BUDGET {
            break;
        }
        let kind = core.views[i].kind;
        let key = view_key(core, kind);
        let want = core.views[i].want_px;
        let Some(scene) = build_view_scene(core, kind, snap.as_deref(), want.map(|v| v as f32))
        else {
            continue;
        };
        let t0 = Instant::now();
        let slot = &mut core.views[i];
        if slot.renderer.is_none() {
            let mut format = PassFormat::figure(gfx.gpu.recommended_sample_count());
            if gfx.direct_views {
                format = format.with_color(gfx.config.format);
            }
            slot.renderer = Some(SceneRenderer::new(&gfx.gpu, format, 2)?);
        }
        let Some(renderer) = slot.renderer.as_mut() else {
            continue;
        };
        if slot.want_px != slot.have_px || slot.target.is_none() {
            let target = OffscreenTarget::with_format(&gfx.gpu, slot.want_px, renderer.format())?;
            match slot.texture {
                _ if gfx.direct_views => {}
                Some(id) => gfx.egui_renderer.update_egui_texture_from_wgpu_texture(
                    &gfx.gpu.device,
                    target.view(),
                    wgpu::FilterMode::Nearest,
                    id,
                ),
                None => {
                    slot.texture = Some(gfx.egui_renderer.register_native_texture(
                        &gfx.gpu.device,
                        target.view(),
                        wgpu::FilterMode::Nearest,
                    ))
                }
            }
            slot.target = Some(target);
            slot.have_px = slot.want_px;
        }
        let Some(target) = slot.target.as_ref() else {
            continue;
        };
        renderer.render_to_target(&gfx.gpu, target, &scene)?;
        slot.shown_seq = if kind == ViewKind::Waterfall {
            snap.as_ref()
                .map_or(0, |s| Arc::as_ptr(&s.waterfall) as u64)
        } else {
            snap.as_ref().map_or(0, |s| s.seq)
        };
        slot.shown_generation = snap.as_ref().map_or(u64::MAX, |s| s.generation);
        slot.shown_steady = snap.as_ref().is_some_and(|s| s.steady);
        slot.shown_key = key;
        slot.last_render = Some(Instant::now());
        slot.last_render_ms = t0.elapsed().as_secs_f64() * 1e3;
    }
    Ok(())
}

/// Where a view's target goes in the swapchain: (origin, extent) [px], or None when the view
/// was not laid out this frame (hidden, or squeezed out) or nothing of it is inside the window.
/// A view resized since its last render is copied at the smaller of its old and new size.
fn copy_region(
    laid_out: bool,
    origin_px: [u32; 2],
    want_px: [u32; 2],
    target_px: [u32; 2],
    surface_px: [u32; 2],
) -> Option<([u32; 2], [u32; 2])> {
    if !laid_out {
        return None;
    }
    let extent: [u32; 2] = std::array::from_fn(|i| {
        target_px[i]
            .min(want_px[i])
            .min(surface_px[i].saturating_sub(origin_px[i]))
    });
    (extent[0] > 0 && extent[1] > 0).then_some((origin_px, extent))
}

/// Clears the swapchain image and copies every rendered view into its place (clipped to the
/// window): the egui pass then draws only the controls and overlays on top.
fn clear_and_copy_views(
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    surface: &wgpu::Texture,
    slots: &[ViewSlot],
    clear: egui::Color32,
) {
    // The swapchain is a non-sRGB format holding gamma-encoded values, as egui writes them.
    let [r, g, b, a] = clear.to_array().map(|c| f64::from(c) / 255.0);
    drop(encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("window clear"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    }));
    let surface_px = [surface.width(), surface.height()];
    for slot in slots {
        let Some(target) = slot.target.as_ref() else {
            continue;
        };
        let Some(([x, y], [w, h])) = copy_region(
            slot.laid_out,
            slot.origin_px,
            slot.want_px,
            target.size_px(),
            surface_px,
        ) else {
            continue;
        };
        encoder.copy_texture_to_texture(
            target.texture().as_image_copy(),
            wgpu::TexelCopyTextureInfo {
                texture: surface,
                mip_level: 0,
                origin: wgpu::Origin3d { x, y, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
}

// --- exports ----------------------------------------------------------------------------------

/// The layout of the visible views as [x0, y0, x1, y1] fractions (for the whole-window export).
fn view_rects(layout: &Layout, visible: &[ViewKind]) -> Vec<(ViewKind, [f32; 4])> {
    let (top, bottom) = Layout::rows(visible);
    let split = if bottom.is_empty() {
        1.0
    } else {
        layout.row_split
    };
    let mut out = Vec::new();
    for (row, (y0, y1)) in [(top, (0.0, split)), (bottom, (split, 1.0))] {
        let total: f32 = row.iter().map(|v| layout.weights[v.index()]).sum();
        let mut x = 0.0;
        for v in row {
            let w = layout.weights[v.index()] / total.max(1e-6);
            out.push((v, [x, y0, x + w, y1]));
            x += w;
        }
    }
    out
}

fn process_exports(gfx: &mut Gfx, core: &mut Core) {
    let requests = std::mem::take(&mut core.exports);
    for r in requests {
        match export_one(gfx, core, r) {
            Ok(paths) => core.push_message(format!(
                "exported {}",
                paths
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            Err(e) => core.push_message(format!("export failed: {e:#}")),
        }
    }
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    crate::output::write_atomic(path, |w| w.write_all(text.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))
}

fn export_one(gfx: &mut Gfx, core: &mut Core, r: ExportRequest) -> Result<Vec<PathBuf>> {
    core.state.export.validate()?;
    let dir = core.state.export.dir.clone();
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let size = [core.state.export.width_px, core.state.export.height_px];
    let snap = core.snapshot.clone();
    let renderer = match gfx.export_renderer.as_mut() {
        Some(r) => r,
        None => {
            let format = PassFormat::figure(gfx.gpu.recommended_sample_count());
            gfx.export_renderer
                .insert(SceneRenderer::new(&gfx.gpu, format, 12)?)
        }
    };
    let mut render_png = |scene: &Scene, path: &Path| -> Result<()> {
        let img = render_scene(&gfx.gpu, renderer, scene, size)?;
        save_png_atomic(&img, path)?;
        Ok(())
    };
    match r {
        ExportRequest::View(kind) => {
            let view_px = size.map(|v| v as f32);
            let scene =
                build_view_scene(core, kind, snap.as_deref(), view_px).ok_or_else(|| {
                    anyhow!("nothing to export yet: the simulation has not published")
                })?;
            let path = fresh_path(&dir, kind.file_stem(), "png");
            render_png(&scene, &path)?;
            Ok(vec![path])
        }
        ExportRequest::Window => {
            let visible = core.state.visible_views();
            let mut parts = Vec::new();
            for (kind, rect) in view_rects(&core.state.layout, &visible) {
                let view_px = [
                    (rect[2] - rect[0]) * size[0] as f32,
                    (rect[3] - rect[1]) * size[1] as f32,
                ];
                if let Some(scene) = build_view_scene(core, kind, snap.as_deref(), view_px) {
                    parts.push((kind, scene, rect));
                }
            }
            let (title, note) = match snap.as_deref() {
                Some(s) => (
                    format!(
                        "gearscope · ω = {:.0} rad/s · {}",
                        s.omega,
                        scenes::status_line(s)
                    ),
                    format!(
                        "b = {:.3e} m · e_r = {:.3e} m · {}",
                        s.params.mesh.b,
                        s.params.mesh.er,
                        scenes::integrator_note(&s.integrator)
                    ),
                ),
                None => ("gearscope".into(), String::new()),
            };
            let scene = scenes::compose(title, note, &parts);
            let path = fresh_path(&dir, "window", "png");
            render_png(&scene, &path)?;
            Ok(vec![path])
        }
        ExportRequest::WaterfallPngCsv => {
            let s = snap.ok_or_else(|| anyhow!("no waterfall yet"))?;
            let paths = fresh_export_set(&dir, "waterfall", &["png", "csv"]);
            let scene = scenes::waterfall_scene(&s.waterfall, core.camera);
            render_png(&scene, &paths[0])?;
            write_text(&paths[1], &export::waterfall_csv(&s.waterfall))?;
            Ok(paths)
        }
        ExportRequest::TrajectoryCsv => {
            let s = snap.ok_or_else(|| anyhow!("no trajectory yet"))?;
            let paths = fresh_export_set(&dir, "trajectory", &["csv", "spectrum.csv"]);
            write_text(&paths[0], &export::trajectory_csv(&s))?;
            write_text(&paths[1], &export::spectrum_csv(&s))?;
            Ok(paths)
        }
    }
}

// --- bench ------------------------------------------------------------------------------------

const BENCH_WARMUP_FRAMES: u64 = 30;
const BENCH_RUN_FRAMES: u64 = 150;
const BENCH_CHANGE_TIMEOUT: Duration = Duration::from_secs(10);
const BENCH_SWEEP_TIMEOUT: Duration = Duration::from_secs(60);

fn bench_before_frame(core: &mut Core) {
    if !core.bench.enabled {
        return;
    }
    let b = &mut core.bench;
    b.phase_frames += 1;
    match b.phase {
        BenchPhase::Warmup if b.phase_frames > BENCH_WARMUP_FRAMES => {
            b.phase = BenchPhase::Run;
            b.phase_frames = 0;
        }
        BenchPhase::Run if b.phase_frames > BENCH_RUN_FRAMES => {
            b.phase = BenchPhase::Change;
            b.phase_frames = 0;
            // The scripted slider change: ω from its value to 1.5× (within the range).
            let from = core.state.omega;
            let to = if from * 1.5 <= 6000.0 {
                from * 1.5
            } else {
                from / 1.5
            };
            if core.state.set_slider(SliderKey::Omega, to).is_ok() {
                core.apply_params();
            }
            core.bench.change_at = Some(Instant::now());
            core.bench.change_generation = core.generation;
        }
        BenchPhase::Change => {
            let timed_out = b
                .change_at
                .is_some_and(|t| t.elapsed() > BENCH_CHANGE_TIMEOUT);
            if (b.steady_visible_ms.is_some() && b.first_visible_ms.is_some()) || timed_out {
                b.phase = BenchPhase::Sweep;
                b.phase_frames = 0;
                core.state.sweep = super::state::SweepSettings {
                    param: SweepParam::Omega,
                    from: 200.0,
                    to: 6000.0,
                    points: 40,
                    ..Default::default()
                };
                core.start_sweep();
                core.bench.sweep_started = Some(Instant::now());
            }
        }
        BenchPhase::Sweep => {
            let timed_out = b
                .sweep_started
                .is_some_and(|t| t.elapsed() > BENCH_SWEEP_TIMEOUT);
            if core.sweep_job.is_none() || timed_out {
                b.sweep_s = b.sweep_started.map(|t| t.elapsed().as_secs_f64());
                b.sweep_done = core.sweep_job.as_ref().map(|j| j.progress());
                b.phase = BenchPhase::Done;
                let report = bench_report(core);
                core.bench.report = Some(report);
            }
        }
        _ => {}
    }
}

fn core_after_frame(core: &mut Core, frame_ms: f64) {
    core.frame_times_ms.push(frame_ms);
    if core.frame_times_ms.len() > 120 {
        core.frame_times_ms.remove(0);
    }
    if !core.bench.enabled {
        return;
    }
    let g = core.bench.change_generation;
    let delta_view = &core.views[ViewKind::Delta.index()];
    let spectrum_view = &core.views[ViewKind::Spectrum.index()];
    let b = &mut core.bench;
    match b.phase {
        BenchPhase::Run => b.run_frames_ms.push(frame_ms),
        BenchPhase::Change => {
            if let Some(t0) = b.change_at {
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                if b.first_visible_ms.is_none() && delta_view.shown_generation == g {
                    b.first_visible_ms = Some(ms);
                }
                if b.steady_visible_ms.is_none()
                    && spectrum_view.shown_generation == g
                    && spectrum_view.shown_steady
                {
                    b.steady_visible_ms = Some(ms);
                    b.steady_sim_s = core.snapshot.as_ref().map(|s| s.t_since_change_s);
                }
            }
        }
        BenchPhase::Sweep => b.sweep_frames_ms.push(frame_ms),
        _ => {}
    }
}

fn stats_line(name: &str, v: &[f64]) -> String {
    if v.is_empty() {
        return format!("{name}: no frames");
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let pct = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    format!(
        "{name}: {} frames, mean {mean:.1} ms, median {:.1} ms, p95 {:.1} ms, max {:.1} ms, >33 ms: {}, >100 ms: {}",
        s.len(),
        pct(0.5),
        pct(0.95),
        s[s.len() - 1],
        s.iter().filter(|&&x| x > 33.0).count(),
        s.iter().filter(|&&x| x > 100.0).count()
    )
}

fn bench_report(core: &Core) -> String {
    let b = &core.bench;
    let snap = core.snapshot.as_deref();
    let mut out = String::new();
    let size = core.state.layout.window_size_px;
    out.push_str(&format!(
        "gearscope gui --bench-ui (window {}×{} px, views re-rendered at most every {} ms)\n",
        size[0],
        size[1],
        VIEW_MIN_INTERVAL.as_millis()
    ));
    if let Some(s) = snap {
        out.push_str(&format!(
            "simulation: {:.2e} steps/s, {:.2} simulated s per wall s at ω = {:.0} rad/s\n",
            s.steps_per_s, s.realtime_ratio, s.omega
        ));
    }
    out.push_str(&stats_line(
        "frame time while the simulation runs",
        &b.run_frames_ms,
    ));
    out.push('\n');
    out.push_str(&format!(
        "slider change (ω ×1.5): first frame showing the new setting (δ(t) view of the new generation) after {}\n",
        b.first_visible_ms.map_or("—".into(), |m| format!("{m:.1} ms"))
    ));
    out.push_str(&format!(
        "slider change: first frame showing the new steady state (spectrum view of a window that starts after the settling time) after {}{}\n",
        b.steady_visible_ms.map_or("— (timed out)".into(), |m| format!("{m:.1} ms")),
        b.steady_sim_s.map_or(String::new(), |t| format!(" ({:.0} ms simulated)", t * 1e3))
    ));
    out.push_str(&stats_line(
        "frame time while a 40-point ω sweep runs",
        &b.sweep_frames_ms,
    ));
    out.push('\n');
    out.push_str(&format!(
        "sweep wall time: {}\n",
        b.sweep_s.map_or("—".into(), |s| format!("{s:.1} s"))
    ));
    if let Some((done, total)) = b.sweep_done {
        out.push_str(&format!(
            "sweep timed out with {done} of {total} points done\n"
        ));
    }
    out
}

// --- the UI -----------------------------------------------------------------------------------

fn ui_root(core: &mut Core, ui: &mut egui::Ui) {
    for slot in &mut core.views {
        slot.laid_out = false;
    }
    shortcuts(core, ui);
    let width = core.state.layout.side_panel_width;
    let mut side_frame = egui::Frame::side_top_panel(&ui.ctx().global_style());
    if core.direct_views {
        // The swapchain is cleared to the panel colour: the panel itself needs no fill
        // (a third of a megapixel less to blend on a software rasteriser).
        side_frame = side_frame.fill(egui::Color32::TRANSPARENT);
    }
    let side = egui::Panel::left("controls")
        .frame(side_frame)
        .resizable(true)
        .default_size(width)
        .min_size(220.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| side_panel(core, ui));
        });
    core.state.layout.side_panel_width = side.response.rect.width();
    // No background fill: the views cover the area (every full-window fill costs a few ms
    // on a software rasteriser).
    egui::CentralPanel::no_frame().show(ui, |ui| views_area(core, ui));
}

fn shortcuts(core: &mut Core, ui: &mut egui::Ui) {
    let ctx = ui.ctx().clone();
    // Keys act only while no text field has the keyboard.
    if ctx.memory(|m| m.focused().is_some()) {
        return;
    }
    let (space, r, e) = ctx.input(|i| {
        (
            i.key_pressed(egui::Key::Space),
            i.key_pressed(egui::Key::R),
            i.key_pressed(egui::Key::E),
        )
    });
    if space {
        core.toggle_pause();
    }
    if r {
        core.restart();
    }
    if e {
        core.exports.push(ExportRequest::Window);
    }
}

/// A typed value field: shows the current value unless being edited; Enter or leaving the
/// field applies `set`, whose error is shown in red below.
fn value_field(
    core: &mut Core,
    ui: &mut egui::Ui,
    id: &str,
    current: String,
    width: f32,
    set: &mut dyn FnMut(&mut Core, &str) -> Result<(), String>,
) -> bool {
    let mut text = core
        .edits
        .get(id)
        .cloned()
        .unwrap_or_else(|| current.clone());
    let resp = ui.add(egui::TextEdit::singleline(&mut text).desired_width(width));
    let mut applied = false;
    if resp.has_focus() {
        core.edits.insert(id.to_string(), text.clone());
    }
    if resp.lost_focus() {
        match set(core, &text) {
            Ok(()) => {
                core.field_errors.remove(id);
                applied = true;
            }
            Err(e) => {
                core.field_errors.insert(id.to_string(), e);
            }
        }
        core.edits.remove(id);
    } else if !resp.has_focus() {
        core.edits.remove(id);
    }
    applied
}

fn field_error(core: &Core, ui: &mut egui::Ui, id: &str) {
    if let Some(e) = core.field_errors.get(id) {
        ui.colored_label(egui::Color32::from_rgb(190, 20, 20), e);
    }
}

fn slider_row(core: &mut Core, ui: &mut egui::Ui, key: SliderKey) {
    let spec = key.spec();
    let id = format!("slider-{key:?}");
    ui.horizontal(|ui| {
        ui.label(egui::RichText::new(spec.label).strong());
        let mut u = spec.to_position(core.state.slider_value(key));
        let resp = ui.add(egui::Slider::new(&mut u, 0.0..=1.0).show_value(false));
        if resp.changed() {
            match core.state.set_slider_position(key, u) {
                Ok(()) => {
                    core.field_errors.remove(&id);
                    core.apply_params();
                }
                Err(e) => {
                    core.field_errors.insert(id.clone(), e.to_string());
                }
            }
        }
        let current = if key == SliderKey::Omega {
            format!("{:.1}", core.state.omega)
        } else {
            format!("{:.3e}", core.state.slider_value(key))
        };
        let applied = value_field(core, ui, &id, current, 70.0, &mut |c, t| {
            let v = parse_number(t).map_err(|e| e.to_string())?;
            c.state.set_slider(key, v).map_err(|e| e.to_string())
        });
        if applied {
            core.apply_params();
        }
        ui.label(spec.unit);
    });
    field_error(core, ui, &id);
}

fn log_factor_row(
    core: &mut Core,
    ui: &mut egui::Ui,
    label: &str,
    id: &str,
    value: f64,
    range: (f64, f64),
    set: fn(&mut AppState, f64) -> Result<(), super::state::StateError>,
) {
    ui.horizontal(|ui| {
        ui.label(label);
        let mut v = value;
        if ui
            .add(
                egui::Slider::new(&mut v, range.0..=range.1)
                    .logarithmic(true)
                    .show_value(false),
            )
            .changed()
        {
            let _ = set(&mut core.state, v);
        }
        value_field(core, ui, id, format!("{value:.0}"), 60.0, &mut |c, t| {
            let v = parse_number(t).map_err(|e| e.to_string())?;
            set(&mut c.state, v).map_err(|e| e.to_string())
        });
        ui.label("×");
    });
    field_error(core, ui, id);
}

fn side_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.heading("gearscope");
    readouts(core, ui);
    ui.separator();
    for key in SliderKey::ALL {
        slider_row(core, ui, key);
    }
    ui.horizontal(|ui| {
        let play = if core.paused { "play" } else { "pause" };
        if ui.button(play).on_hover_text("Space").clicked() {
            core.toggle_pause();
        }
        if ui
            .button("step")
            .on_hover_text("one driving-gear revolution")
            .clicked()
        {
            core.paused = true;
            core.sim.send(Command::Step);
        }
        if ui.button("restart from rest").on_hover_text("R").clicked() {
            core.restart();
        }
    });
    log_factor_row(
        core,
        ui,
        "time dilation",
        "dilation",
        core.state.time_dilation,
        DILATION_RANGE,
        AppState::set_time_dilation,
    );
    log_factor_row(
        core,
        ui,
        "exaggeration",
        "exaggeration",
        core.state.exaggeration,
        EXAGGERATION_RANGE,
        AppState::set_exaggeration,
    );
    integrator_rows(core, ui);

    egui::CollapsingHeader::new("presets (paper's figures)").show(ui, |ui| {
        for p in presets() {
            if ui.button(p.name).clicked() {
                match core.state.apply_preset(&p) {
                    Ok(()) => core.apply_params(),
                    Err(e) => core.push_message(format!("preset: {e}")),
                }
            }
        }
    });
    egui::CollapsingHeader::new("views").show(ui, |ui| {
        for v in ViewKind::ALL {
            ui.checkbox(&mut core.state.views[v.index()], v.title());
        }
    });
    egui::CollapsingHeader::new("sweep (background)").show(ui, |ui| sweep_panel(core, ui));
    egui::CollapsingHeader::new("export").show(ui, |ui| export_panel(core, ui));
    egui::CollapsingHeader::new("parameter file").show(ui, |ui| file_panel(core, ui));
    for (section, fields) in param_groups() {
        egui::CollapsingHeader::new(format!("[{section}]")).show(ui, |ui| {
            egui::Grid::new(format!("grid-{section}"))
                .num_columns(2)
                .show(ui, |ui| {
                    for f in fields {
                        let name = f.path.split('.').nth(1).unwrap_or(f.path);
                        ui.label(name).on_hover_text(f.doc);
                        if is_bool_key(f.path) {
                            let mut b = matches!(
                                core.state.params.get(f.path),
                                Some(crate::params::Value::Bool(true))
                            );
                            if ui.checkbox(&mut b, "").changed()
                                && core
                                    .state
                                    .set_param_text(f.path, if b { "true" } else { "false" })
                                    .is_ok()
                            {
                                core.apply_params();
                            }
                        } else {
                            let id = format!("param-{}", f.path);
                            let path = f.path;
                            let current = param_text(&core.state.params, path);
                            let applied =
                                value_field(core, ui, &id, current, 110.0, &mut |c, t| {
                                    c.state.set_param_text(path, t).map_err(|e| e.to_string())
                                });
                            if applied {
                                core.apply_params();
                            }
                        }
                        ui.end_row();
                        if let Some(e) =
                            core.field_errors.get(&format!("param-{}", f.path)).cloned()
                        {
                            ui.label("");
                            ui.colored_label(egui::Color32::from_rgb(190, 20, 20), e);
                            ui.end_row();
                        }
                    }
                });
        });
    }
    ui.separator();
    ui.label(egui::RichText::new("Space play/pause · R restart · E export window").small());
    for m in &core.messages {
        ui.label(egui::RichText::new(m).small());
    }
}

fn readouts(core: &mut Core, ui: &mut egui::Ui) {
    let Some(s) = core.snapshot.clone() else {
        ui.label("starting the simulation…");
        return;
    };
    if let Some(d) = &s.diverged {
        ui.colored_label(egui::Color32::from_rgb(190, 20, 20), d.clone());
        if ui.button("restart from rest").clicked() {
            core.restart();
        }
    }
    let (text, color) = match s.impact {
        Some(i) => {
            let c = crate::figures::impact_color(i);
            (i.describe().to_string(), crate::render::color32(c))
        }
        None => ("settling…".into(), egui::Color32::GRAY),
    };
    egui::Grid::new("readouts").num_columns(2).show(ui, |ui| {
        ui.label("impact");
        ui.colored_label(color, egui::RichText::new(text).strong());
        ui.end_row();
        ui.label("motion");
        ui.label(&s.motion_text);
        ui.end_row();
        ui.label("f_r, f_m");
        ui.label(format!("{:.2} Hz, {:.1} Hz", s.f_r, s.f_m));
        ui.end_row();
        ui.label("T_c");
        ui.label(format!(
            "{:.3} ms ({} rev)",
            s.common_period_s * 1e3,
            s.revs_per_common_period
        ));
        ui.end_row();
        if let Some(st) = &s.stats {
            ui.label("δ min…max");
            ui.label(format!("{:.2e} … {:.2e} m", st.delta_min, st.delta_max));
            ui.end_row();
        }
        ui.label("simulation");
        ui.label(format!(
            "{:.2}× real time{}",
            s.realtime_ratio,
            if s.paused { " (paused)" } else { "" }
        ));
        ui.end_row();
        let ft = &core.frame_times_ms;
        if !ft.is_empty() {
            ui.label("frame");
            ui.label(format!(
                "{:.1} ms",
                ft.iter().sum::<f64>() / ft.len() as f64
            ));
            ui.end_row();
        }
    });
}

fn sweep_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("parameter");
        egui::ComboBox::from_id_salt("sweep-param")
            .selected_text(core.state.sweep.param.label())
            .show_ui(ui, |ui| {
                for p in SweepParam::ALL {
                    let before = core.state.sweep.param;
                    ui.selectable_value(&mut core.state.sweep.param, p, p.label());
                    if core.state.sweep.param != before {
                        let spec = p.slider().spec();
                        core.state.sweep.from = spec.min.max(if p == SweepParam::Backlash {
                            2e-5
                        } else {
                            spec.min
                        });
                        core.state.sweep.to = spec.max;
                    }
                }
            });
    });
    ui.horizontal(|ui| {
        ui.label("from");
        value_field(
            core,
            ui,
            "sweep-from",
            format!("{:e}", core.state.sweep.from),
            70.0,
            &mut |c, t| {
                c.state.sweep.from = parse_number(t).map_err(|e| e.to_string())?;
                Ok(())
            },
        );
        ui.label("to");
        value_field(
            core,
            ui,
            "sweep-to",
            format!("{:e}", core.state.sweep.to),
            70.0,
            &mut |c, t| {
                c.state.sweep.to = parse_number(t).map_err(|e| e.to_string())?;
                Ok(())
            },
        );
    });
    ui.horizontal(|ui| {
        ui.label("points");
        value_field(
            core,
            ui,
            "sweep-points",
            core.state.sweep.points.to_string(),
            50.0,
            &mut |c, t| {
                c.state.sweep.points = t
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{t}` is not a whole number"))?;
                Ok(())
            },
        );
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut core.state.sweep.down, "downward");
        ui.checkbox(
            &mut core.state.sweep.continue_state,
            "continue each point's state",
        )
        .on_hover_text(
            "each point starts where the previous one ended: jumps and hysteresis show \
                 (sweep up, then down); the points run one after another",
        );
    });
    ui.horizontal(|ui| {
        let running = core.sweep_job.is_some();
        if ui
            .add_enabled(!running, egui::Button::new("start sweep"))
            .clicked()
        {
            core.start_sweep();
        }
        if ui
            .add_enabled(running, egui::Button::new("cancel"))
            .clicked()
        {
            if let Some(j) = core.sweep_job.take() {
                j.cancel();
            }
            core.sweep_message = "cancelled".into();
        }
    });
    if let Some(j) = &core.sweep_job {
        let (done, total) = j.progress();
        ui.add(
            egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                .text(format!("{done}/{total}")),
        );
    }
    if !core.sweep_message.is_empty() {
        ui.label(&core.sweep_message);
    }
}

fn export_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("folder");
        let mut dir = core.state.export.dir.display().to_string();
        if ui
            .add(egui::TextEdit::singleline(&mut dir).desired_width(150.0))
            .changed()
        {
            core.state.export.dir = PathBuf::from(dir);
        }
    });
    ui.horizontal(|ui| {
        ui.label("size");
        value_field(
            core,
            ui,
            "export-w",
            core.state.export.width_px.to_string(),
            50.0,
            &mut |c, t| {
                c.state.export.width_px = t
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{t}` is not a whole number"))?;
                c.state.export.validate().map_err(|e| e.to_string())
            },
        );
        ui.label("×");
        value_field(
            core,
            ui,
            "export-h",
            core.state.export.height_px.to_string(),
            50.0,
            &mut |c, t| {
                c.state.export.height_px = t
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{t}` is not a whole number"))?;
                c.state.export.validate().map_err(|e| e.to_string())
            },
        );
        ui.label("px");
    });
    field_error(core, ui, "export-w");
    field_error(core, ui, "export-h");
    if ui.button("whole window (PNG)").on_hover_text("E").clicked() {
        core.exports.push(ExportRequest::Window);
    }
    if ui.button("waterfall (PNG + CSV)").clicked() {
        core.exports.push(ExportRequest::WaterfallPngCsv);
    }
    if ui.button("trajectory + spectrum (CSV)").clicked() {
        core.exports.push(ExportRequest::TrajectoryCsv);
    }
    ui.label(egui::RichText::new("each view: the PNG button in its corner; files get a fresh numbered name, nothing is overwritten").small());
}

fn file_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.add(egui::TextEdit::singleline(&mut core.params_path_text).desired_width(220.0));
    ui.horizontal(|ui| {
        let path = PathBuf::from(core.params_path_text.trim());
        if ui.button("open").clicked() {
            match Params::from_file(&path) {
                Ok(p) => {
                    core.state.params = p;
                    core.state.last_params_file = Some(path.clone());
                    core.apply_params();
                    core.push_message(format!("opened {}", path.display()));
                }
                Err(e) => core.push_message(format!("open failed: {e}")),
            }
        }
        if ui.button("save").clicked() {
            match save_params(&path, &core.state.params, false) {
                Ok(()) => {
                    core.state.last_params_file = Some(path.clone());
                    core.push_message(format!("saved {}", path.display()));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    core.confirm_overwrite = Some(path.clone());
                }
                Err(e) => core.push_message(format!("save failed: {e}")),
            }
        }
    });
    if let Some(path) = core.confirm_overwrite.clone() {
        ui.colored_label(
            egui::Color32::from_rgb(160, 90, 0),
            format!("{} exists: overwrite?", path.display()),
        );
        ui.horizontal(|ui| {
            if ui.button("overwrite").clicked() {
                match save_params(&path, &core.state.params, true) {
                    Ok(()) => {
                        core.state.last_params_file = Some(path.clone());
                        core.push_message(format!("saved {}", path.display()));
                    }
                    Err(e) => core.push_message(format!("save failed: {e}")),
                }
                core.confirm_overwrite = None;
            }
            if ui.button("keep the file").clicked() {
                core.confirm_overwrite = None;
            }
        });
    }
}

/// Separator thickness between views [points].
const SEPARATOR_PT: f32 = 6.0;

fn views_area(core: &mut Core, ui: &mut egui::Ui) {
    let area = ui.available_rect_before_wrap();
    let ppp = ui.ctx().pixels_per_point();
    let visible = core.state.visible_views();
    if visible.is_empty() {
        ui.label("all views are hidden: switch them on under “views”");
        return;
    }
    let (top, bottom) = Layout::rows(&visible);
    let split_y = if bottom.is_empty() {
        area.bottom()
    } else {
        area.top() + area.height() * core.state.layout.row_split
    };
    let rows = [
        (
            top,
            egui::Rect::from_min_max(
                area.min,
                egui::pos2(area.right(), split_y - SEPARATOR_PT * 0.5),
            ),
        ),
        (
            bottom,
            egui::Rect::from_min_max(
                egui::pos2(area.left(), split_y + SEPARATOR_PT * 0.5),
                area.max,
            ),
        ),
    ];
    if !rows[1].0.is_empty() {
        let sep = egui::Rect::from_min_max(
            egui::pos2(area.left(), split_y - SEPARATOR_PT * 0.5),
            egui::pos2(area.right(), split_y + SEPARATOR_PT * 0.5),
        );
        let resp = ui
            .interact(sep, ui.scope_id().with("row-split"), egui::Sense::drag())
            .on_hover_cursor(egui::CursorIcon::ResizeVertical);
        if resp.dragged() {
            let split = core.state.layout.row_split + resp.drag_delta().y / area.height().max(1.0);
            core.state.layout.set_row_split(split);
        }
    }
    for (row, rect) in rows {
        if row.is_empty() || rect.height() < 10.0 {
            continue;
        }
        let total: f32 = row
            .iter()
            .map(|v| core.state.layout.weights[v.index()])
            .sum();
        let usable = rect.width() - SEPARATOR_PT * (row.len() as f32 - 1.0);
        let mut x = rect.left();
        for (j, v) in row.iter().enumerate() {
            let w = usable * core.state.layout.weights[v.index()] / total.max(1e-6);
            let r = egui::Rect::from_min_max(
                egui::pos2(x, rect.top()),
                egui::pos2(x + w, rect.bottom()),
            );
            view_widget(core, ui, *v, r, ppp);
            x += w;
            if j + 1 < row.len() {
                let sep = egui::Rect::from_min_max(
                    egui::pos2(x, rect.top()),
                    egui::pos2(x + SEPARATOR_PT, rect.bottom()),
                );
                let resp = ui
                    .interact(
                        sep,
                        ui.scope_id().with(("col-split", v.index())),
                        egui::Sense::drag(),
                    )
                    .on_hover_cursor(egui::CursorIcon::ResizeHorizontal);
                if resp.dragged() {
                    let pair = core.state.layout.weights[v.index()]
                        + core.state.layout.weights[row[j + 1].index()];
                    let share = resp.drag_delta().x / (usable * pair / total.max(1e-6)).max(1.0);
                    core.state.layout.drag_separator(*v, row[j + 1], share);
                }
                x += SEPARATOR_PT;
            }
        }
    }
}

fn view_widget(core: &mut Core, ui: &mut egui::Ui, kind: ViewKind, rect: egui::Rect, ppp: f32) {
    let slot = &mut core.views[kind.index()];
    slot.want_px = [
        (rect.width() * ppp).round().max(1.0) as u32,
        (rect.height() * ppp).round().max(1.0) as u32,
    ];
    slot.origin_px = [
        (rect.left() * ppp).round().max(0.0) as u32,
        (rect.top() * ppp).round().max(0.0) as u32,
    ];
    slot.laid_out = true;
    let resp = match slot.texture {
        // The view's pixels are copied into the swapchain under the egui pass.
        _ if core.direct_views && slot.target.is_some() => ui.interact(
            rect,
            ui.scope_id().with(("view", kind.index())),
            egui::Sense::click_and_drag(),
        ),
        Some(id) if !core.direct_views => {
            let img = egui::Image::new(egui::load::SizedTexture::new(id, rect.size()))
                .sense(egui::Sense::click_and_drag());
            ui.put(rect, img)
        }
        _ => {
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_gray(245));
            ui.interact(
                rect,
                ui.scope_id().with(("view", kind.index())),
                egui::Sense::hover(),
            )
        }
    };
    if kind == ViewKind::Waterfall {
        if resp.dragged() {
            let d = resp.drag_delta();
            core.camera.yaw_rad -= d.x * 0.01;
            core.camera.pitch_rad = (core.camera.pitch_rad + d.y * 0.01).clamp(-0.2, 1.5);
            core.camera_key += 1;
        }
        if resp.hovered() {
            let scroll = ui.ctx().input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                core.camera.distance =
                    (core.camera.distance * (-scroll * 0.003).exp()).clamp(1.2, 10.0);
                core.camera_key += 1;
            }
        }
        if resp.double_clicked() {
            core.camera = scenes::default_waterfall_camera();
            core.camera_key += 1;
        }
    }
    // In the corner the scene keeps free of its title.
    let corner = crate::figures::scene::TITLE_CORNER_PT;
    let button = egui::Rect::from_min_size(
        rect.right_top() + egui::vec2(4.0 - corner, 4.0),
        egui::vec2(corner - 8.0, 18.0),
    );
    if ui
        .put(
            button,
            egui::Button::new(egui::RichText::new("PNG").small()),
        )
        .on_hover_text(format!("export the {} view", kind.title()))
        .clicked()
    {
        core.exports.push(ExportRequest::View(kind));
    }
}

/// A typed number applied through one of the state's validating setters.
fn number_field(
    core: &mut Core,
    ui: &mut egui::Ui,
    id: &str,
    current: String,
    set: fn(&mut AppState, f64) -> Result<(), super::state::StateError>,
) -> bool {
    value_field(core, ui, id, current, 80.0, &mut |c, t| {
        let v = parse_number(t).map_err(|e| e.to_string())?;
        set(&mut c.state, v).map_err(|e| e.to_string())
    })
}

/// Integrator choice, step and (adaptive) tolerance; a change continues from the current state.
fn integrator_rows(core: &mut Core, ui: &mut egui::Ui) {
    let name = |m: Method| match m {
        Method::Newmark => "Newmark-β (paper's)",
        Method::Rk4 => "RK4, fixed step",
        Method::Adaptive => "adaptive DOPRI5",
    };
    let before = core.state.method;
    ui.horizontal(|ui| {
        ui.label("integrator");
        egui::ComboBox::from_id_salt("integrator")
            .selected_text(name(before))
            .width(150.0)
            .show_ui(ui, |ui| {
                for m in [Method::Newmark, Method::Rk4, Method::Adaptive] {
                    ui.selectable_value(&mut core.state.method, m, name(m));
                }
            });
    });
    let mut changed = core.state.method != before;
    ui.horizontal(|ui| {
        let step_label = if core.state.method == Method::Adaptive {
            "output step"
        } else {
            "step"
        };
        ui.label(step_label);
        let dt_text = format!("{:.3e}", core.state.dt_s);
        changed |= number_field(core, ui, "dt", dt_text, AppState::set_dt);
        ui.label("s (whole steps per rev.)");
    });
    field_error(core, ui, "dt");
    if core.state.method == Method::Adaptive {
        ui.horizontal(|ui| {
            ui.label("relative tolerance");
            let rtol_text = format!("{:.1e}", core.state.rtol);
            changed |= number_field(core, ui, "rtol", rtol_text, AppState::set_rtol);
        });
        field_error(core, ui, "rtol");
    }
    if changed {
        core.generation += 1;
        core.sim.send(Command::SetIntegrator {
            settings: core.state.integrator(),
            generation: core.generation,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::copy_region;

    /// A view that is no longer laid out (hidden, or its row squeezed out) must not be copied:
    /// its last image would cover whatever now occupies its old place.
    #[test]
    fn views_not_laid_out_are_not_copied() {
        assert_eq!(
            copy_region(false, [300, 0], [400, 300], [400, 300], [1280, 800]),
            None
        );
        assert_eq!(
            copy_region(true, [300, 0], [400, 300], [400, 300], [1280, 800]),
            Some(([300, 0], [400, 300]))
        );
    }

    /// Copies stay inside the window and within both the old and the new size of a view.
    #[test]
    fn copies_are_clipped() {
        // Window shrank under the view.
        assert_eq!(
            copy_region(true, [1000, 600], [400, 300], [400, 300], [1280, 800]),
            Some(([1000, 600], [280, 200]))
        );
        // Resized since its last render: the smaller of the two.
        assert_eq!(
            copy_region(true, [0, 0], [200, 500], [400, 300], [1280, 800]),
            Some(([0, 0], [200, 300]))
        );
        // Entirely outside.
        assert_eq!(
            copy_region(true, [1280, 0], [400, 300], [400, 300], [1280, 800]),
            None
        );
    }
}
