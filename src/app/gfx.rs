//! The window's GPU side: the winit window, its wgpu surface and adapter, and egui's state
//! and renderer (plus the renderer of exports, made at the first export).

use anyhow::{anyhow, Context as _, Result};
use gearscope_render::scene::SceneRenderer;
use gearscope_render::GpuContext;
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

pub(super) struct Gfx {
    pub(super) window: Arc<Window>,
    pub(super) gpu: GpuContext,
    pub(super) surface: wgpu::Surface<'static>,
    pub(super) config: wgpu::SurfaceConfiguration,
    pub(super) can_read_back: bool,
    /// The swapchain accepts copies of view targets (see the session's `ViewsState::direct`).
    pub(super) direct_views: bool,
    pub(super) egui_ctx: egui::Context,
    pub(super) egui_state: egui_winit::State,
    pub(super) egui_renderer: egui_wgpu::Renderer,
    pub(super) export_renderer: Option<SceneRenderer>,
}

impl Gfx {
    /// Opens the window at `[w, h]` physical pixels with its surface, adapter and egui.
    pub(super) fn new(event_loop: &ActiveEventLoop, [w, h]: [u32; 2]) -> Result<Gfx> {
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
        // The figures' typeface (DejaVu Sans), so that the window and print agree.
        egui_ctx.set_fonts(gearscope_render::scene::fonts());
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
}
