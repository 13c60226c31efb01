//! The window: winit 0.30 [`ApplicationHandler`], a wgpu surface, egui-winit + egui-wgpu for
//! the panels (`gfx.rs`), and the views rendered offscreen by
//! [`SceneRenderer`](gearscope_render::scene::SceneRenderer) into textures that egui shows. A
//! view is re-rendered when its data changed, within a per-frame budget of `FRAME_TARGET_MS`
//! (`views.rs`) less the rest of the frame, by each view's measured cost, so frames stay
//! within the target on a software adapter and every view redraws each frame on a GPU.

use super::export_views::process_exports;
use super::gfx::Gfx;
use super::script::ScriptStep;
use super::session::{BenchPhase, Core};
use super::side_panel::ui_root;
use super::state::AppState;
use super::ui_bench::{bench_before_frame, core_after_frame};
use super::views::{clear_and_copy_views, render_views};
use anyhow::{anyhow, Context as _, Result};
use gearscope_core::files::write_file;
use gearscope_render::{begin_color_pass, encode_png, TextureReadback};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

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
    /// What the screenshot may replace.
    pub write_policy: gearscope_core::files::WritePolicy,
}

/// Frames are paced to at most ~60 per second on a GPU...
pub(super) const FRAME_INTERVAL: Duration = Duration::from_micros(16_600);
/// ... and ~33 on a software adapter, whose rasteriser shares the CPU with the simulation:
/// enough for the animated gears' 30 redraws a second, and the simulation keeps its core.
pub(super) const FRAME_INTERVAL_SOFTWARE: Duration = Duration::from_millis(30);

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
    if !app.core.script_failures.is_empty() {
        return Err(anyhow!(
            "the script did not run as written: {}",
            app.core.script_failures.join("; ")
        ));
    }
    Ok(app.core.diag.bench.report.take())
}

pub(super) struct App {
    pub(super) gfx: Option<Gfx>,
    pub(super) core: Core,
    pub(super) opts: GuiOptions,
    pub(super) fatal: Option<anyhow::Error>,
    pub(super) next_frame_at: Instant,
}

impl App {
    fn new(opts: GuiOptions) -> Result<App> {
        let core = Core::new(
            opts.state.clone(),
            opts.state_file.clone(),
            &opts.messages,
            opts.bench,
        )?;
        Ok(App {
            gfx: None,
            core,
            opts,
            fatal: None,
            next_frame_at: Instant::now(),
        })
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let frame_start = Instant::now();
        let Some(gfx) = self.gfx.as_mut() else {
            return Ok(());
        };
        let core = &mut self.core;
        core.keep_sim_alive();
        if let Some(s) = core.sim.live.try_latest() {
            core.sim.snapshot = Some(s);
        }
        core.sweep.poll();
        core.map.poll();
        let frame_no = core.frame;
        let due: Vec<ScriptStep> = self
            .opts
            .script
            .iter()
            .filter(|s| s.frame == frame_no)
            .cloned()
            .collect();
        for step in due {
            core.apply_script(&step);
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
                &self.core.views.slots,
                ctx.global_style().visuals.panel_fill,
            );
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(wgpu::Color::WHITE)
        };
        {
            let mut pass =
                begin_color_pass(&mut encoder, "egui", &view, egui_load).forget_lifetime();
            gfx.egui_renderer.render(&mut pass, &primitives, &screen);
        }
        let last_frame = self.opts.frames.is_some_and(|n| frame_no + 1 >= n);
        let readback = if last_frame && self.opts.screenshot.is_some() {
            if !gfx.can_read_back {
                return Err(anyhow!(
                    "this surface cannot be read back (no COPY_SRC usage or an unusual format); \
                     export the views with the Export buttons instead"
                ));
            }
            Some(TextureReadback::record(
                dev,
                &mut encoder,
                &surface_texture.texture,
            ))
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
            let mut img = rb.finish(&gfx.gpu)?;
            // The window is opaque whatever alpha the swapchain holds.
            for px in img.pixels_mut() {
                px.0[3] = 255;
            }
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            let png = encode_png(&img)?;
            write_file(path, self.opts.write_policy, |w| w.write_all(&png))?;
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
                    .slots
                    .iter()
                    .map(|v| format!("{:.0}", v.last_render_ms))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        let views_ms = (t_views - t_ui).as_secs_f64() * 1e3;
        self.core.views.frame_other_ms =
            0.8 * self.core.views.frame_other_ms + 0.2 * (frame_ms - views_ms).max(0.0);
        core_after_frame(&mut self.core, frame_ms);
        self.core.frame += 1;
        if self.opts.frames.is_some_and(|n| self.core.frame >= n)
            || self.core.diag.bench.phase == BenchPhase::Done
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
        match Gfx::new(event_loop, self.core.state.layout.window_size_px) {
            Ok(g) => {
                g.window.request_redraw();
                self.core.views.direct = g.direct_views;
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
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                gfx.config.width = size.width;
                gfx.config.height = size.height;
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                self.core.state.layout.window_size_px = [size.width, size.height];
            }
            WindowEvent::RedrawRequested => {
                // Paced from the frame's start: a frame that takes longer than the interval
                // is followed at once (pacing from its end capped the window at 1/(frame +
                // interval), 24 frames a second on a software adapter).
                let started = Instant::now();
                if let Err(e) = self.frame(event_loop) {
                    self.fatal = Some(e);
                    event_loop.exit();
                    return;
                }
                let interval = match &self.gfx {
                    Some(g) if g.gpu.is_software() => FRAME_INTERVAL_SOFTWARE,
                    _ => FRAME_INTERVAL,
                };
                self.next_frame_at = started + interval;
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
