//! The views' redraws: which views are stale, rendering them within the frame's budget into
//! their offscreen targets (the session's view slots), and copying them into the swapchain.

use super::gfx::Gfx;
use super::live::Snapshot;
use super::scenes;
use super::session::{Core, Shown, ViewKey, ViewSlot};
use super::state::ViewKind;
use anyhow::Result;
use gearscope_render::scene::{Scene, SceneRenderer};
use gearscope_render::{OffscreenTarget, PassFormat};
use std::time::{Duration, Instant};

/// The frame time the window keeps to [ms]: the views are redrawn within what the rest of
/// the frame (controls, copies, present) leaves of it, by each view's measured cost on the
/// adapter in use. On a hardware GPU that is every view every frame; on a software
/// rasteriser the animated gears first, the others as the budget allows.
pub(super) const FRAME_TARGET_MS: f64 = 33.0;
/// A view not redrawn for this long is redrawn first, even over the budget: none starves.
const VIEW_STARVE: Duration = Duration::from_millis(300);
/// Kept free of the frame target [ms]: view costs vary from frame to frame by about this.
const VIEW_MARGIN_MS: f64 = 5.0;

// --- views ------------------------------------------------------------------------------------

pub(super) fn view_key(core: &Core, kind: ViewKind) -> ViewKey {
    match kind {
        ViewKind::Gears => ViewKey::Gears {
            // A new picture every frame: the animation moves with wall time.
            anim_frame: core.frame,
            exaggeration: core.state.exaggeration,
            time_dilation: core.state.time_dilation,
        },
        ViewKind::Waterfall => ViewKey::Waterfall {
            rows_generation: core
                .sim
                .snapshot
                .as_ref()
                .map_or(0, |s| s.waterfall_generation),
            camera_generation: core.views.camera_generation,
        },
        ViewKind::Bifurcation => {
            let (points_done, points_shown) = core.sweep.job.as_ref().map_or((0, 0), |j| {
                (j.progress().0, j.partial().map_or(0, |o| o.points.len()))
            });
            ViewKey::Bifurcation {
                sweep_generation: core.sweep.generation,
                points_done,
                points_shown,
            }
        }
        _ => ViewKey::SnapshotOnly,
    }
}

/// Whether the view shows data of the snapshot (the bifurcation shows the sweep).
pub(super) fn depends_on_snapshot(kind: ViewKind) -> bool {
    !matches!(kind, ViewKind::Bifurcation | ViewKind::Waterfall)
}

/// The scene of one view drawn at `size_px` (its aspect decides the phase portraits' layout).
pub(super) fn build_view_scene(
    core: &Core,
    kind: ViewKind,
    snap: Option<&Snapshot>,
    size_px: [f32; 2],
) -> Option<Scene> {
    let aspect = size_px[0] / size_px[1].max(1.0);
    match kind {
        ViewKind::Bifurcation => {
            let progress = core.sweep.job.as_ref().map(|j| j.progress());
            // While a sweep runs, the points it has finished (none yet: a progress message)
            // over the last sweep; else the last sweep over the one before.
            let running = core.sweep.job.as_ref().map(|j| j.partial());
            let (shown, previous) = match &running {
                Some(partial) => (partial.as_deref(), core.sweep.outcome.as_deref()),
                None => (
                    core.sweep.outcome.as_deref(),
                    core.sweep.previous.as_deref(),
                ),
            };
            Some(scenes::bifurcation_scene(shown, previous, progress, aspect))
        }
        ViewKind::Waterfall => {
            let rows = snap.map(|s| s.waterfall.clone()).unwrap_or_default();
            Some(scenes::waterfall_scene(&rows, core.views.camera))
        }
        _ => {
            let s = snap?;
            Some(match kind {
                ViewKind::Gears => {
                    let t = core.views.anim_start.elapsed().as_secs_f64();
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

/// Renders the stale views within the frame's budget: [`FRAME_TARGET_MS`] less the rest of
/// the frame. Views never drawn go first, then views showing an older parameter generation
/// (δ(t) first of them), then the animated gears, then views not redrawn for
/// [`VIEW_STARVE`], then the oldest; a view
/// whose measured cost no longer fits waits for a later frame, except that one view a frame
/// may go over (the first, or the most urgent behind a change or starving).
pub(super) fn render_views(gfx: &mut Gfx, core: &mut Core) -> Result<()> {
    let snap = core.sim.snapshot.clone();
    let now = Instant::now();
    let visible = core.state.visible_views();
    let mut stale: Vec<usize> = Vec::new();
    for kind in &visible {
        let i = kind.index();
        let key = view_key(core, *kind);
        let slot = &core.views.slots[i];
        if slot.want_px[0] < 16 || slot.want_px[1] < 16 {
            continue;
        }
        let resized = slot.want_px != slot.have_px;
        let data_changed =
            depends_on_snapshot(*kind) && snap.as_ref().is_some_and(|s| s.seq != slot.shown.seq);
        let key_changed = slot.shown.key != Some(key);
        if resized || data_changed || key_changed {
            stale.push(i);
        }
    }
    let generation = snap.as_ref().map_or(u64::MAX, |s| s.generation);
    // δ(t) shows a change first, then the gears and the spectrum.
    let urgency = |k: ViewKind| match k {
        ViewKind::Delta => 0,
        ViewKind::Gears => 1,
        ViewKind::Spectrum => 2,
        _ => 3,
    };
    // Each stale view with whether it lags a parameter change and whether it starves.
    let mut stale: Vec<(usize, bool, bool)> = stale
        .into_iter()
        .map(|i| {
            let v = &core.views.slots[i];
            let behind = depends_on_snapshot(v.kind) && v.shown.generation != generation;
            let starving = v
                .last_render
                .is_none_or(|t| now.duration_since(t) >= VIEW_STARVE);
            (i, behind, starving)
        })
        .collect();
    stale.sort_by_key(|&(i, behind, starving)| {
        let v = &core.views.slots[i];
        // A view never drawn shows nothing at all: it goes first.
        let class = if v.last_render.is_none() {
            0
        } else if behind {
            1
        } else if v.kind == ViewKind::Gears {
            2
        } else if starving {
            3
        } else {
            4
        };
        (
            class,
            if behind { urgency(v.kind) } else { 0 },
            v.last_render,
        )
    });
    let mut remaining_ms =
        (FRAME_TARGET_MS - core.views.frame_other_ms - VIEW_MARGIN_MS).clamp(4.0, FRAME_TARGET_MS);
    let mut drawn = 0usize;
    // One view a frame may go over the budget (the first, or the most urgent one behind a
    // change or starving); the others wait for a frame with room.
    let mut over_budget_used = false;
    // GPU work still queued from the last frame would be charged to the first view.
    let _ = gfx.gpu.device.poll(wgpu::PollType::wait_indefinitely());
    let trace = std::env::var_os("GEARSCOPE_VIEW_TRACE").is_some();
    for (i, behind, starving) in stale {
        let v = &core.views.slots[i];
        let cost = v.cost_ms.unwrap_or(0.0);
        if cost > remaining_ms {
            if drawn > 0 && (over_budget_used || !(behind || starving)) {
                continue;
            }
            over_budget_used = true;
        }
        let t0 = Instant::now();
        // Pipelines and targets made in this draw are one-off costs, not the view's.
        let mut one_off = false;
        let kind = core.views.slots[i].kind;
        let key = view_key(core, kind);
        let want = core.views.slots[i].want_px;
        let Some(scene) = build_view_scene(core, kind, snap.as_deref(), want.map(|v| v as f32))
        else {
            continue;
        };
        let slot = &mut core.views.slots[i];
        if slot.renderer.is_none() {
            let mut format = PassFormat::figure(gfx.gpu.recommended_sample_count());
            if gfx.direct_views {
                format = format.with_color(gfx.config.format);
            }
            // Three panels at most: the bifurcation view's two diagrams and its λ1 strip.
            slot.renderer = Some(SceneRenderer::new(&gfx.gpu, format, 3)?);
            one_off = true;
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
            one_off = true;
        }
        let Some(target) = slot.target.as_ref() else {
            continue;
        };
        renderer.render_to_target(&gfx.gpu, target, &scene)?;
        // The GPU's part of the cost too (on a software adapter most of it): the frame would
        // wait for it at present anyway.
        let _ = gfx.gpu.device.poll(wgpu::PollType::wait_indefinitely());
        slot.shown = Shown {
            seq: snap.as_ref().map_or(0, |s| s.seq),
            generation: snap.as_ref().map_or(u64::MAX, |s| s.generation),
            steady: snap.as_ref().is_some_and(|s| s.steady),
            key: Some(key),
        };
        slot.last_render = Some(Instant::now());
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        slot.last_render_ms = ms;
        if !one_off || slot.cost_ms.is_none() {
            slot.cost_ms = Some(match (slot.cost_ms, one_off) {
                // A first draw's cost holds its one-off work: a guess until the next draw.
                (None, true) => ms.min(FRAME_TARGET_MS),
                (None, false) => ms,
                (Some(c), _) => 0.7 * c + 0.3 * ms,
            });
        }
        slot.redraws += 1;
        remaining_ms -= ms;
        drawn += 1;
        if trace {
            eprintln!(
                "frame {}: {} {ms:.1} ms, {remaining_ms:.1} ms left",
                core.frame,
                kind.file_stem()
            );
        }
    }
    Ok(())
}

/// Where a view's target goes in the swapchain: (origin, extent) [px], or None when the view
/// was not laid out this frame (hidden, or squeezed out) or nothing of it is inside the window.
/// A view resized since its last render is copied at the smaller of its old and new size.
pub(super) fn copy_region(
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
pub(super) fn clear_and_copy_views(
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

#[cfg(test)]
mod tests {
    use super::copy_region;

    /// A view that is no longer laid out (hidden, or its row squeezed out) must not be copied:
    /// its last image would cover whatever now occupies its old place.
    #[test]
    pub(super) fn views_not_laid_out_are_not_copied() {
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
    pub(super) fn copies_are_clipped() {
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
