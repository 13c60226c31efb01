//! The views as the window holds them: each view's offscreen target and what it last showed,
//! the waterfall's camera, the animation's clock and what the rest of the frame costs.

use crate::app::scenes;
use crate::app::state::ViewKind;
use gearscope_render::scene::SceneRenderer;
use gearscope_render::{OffscreenTarget, OrbitCamera};
use std::time::Instant;

pub(crate) struct ViewsState {
    /// One slot a view, indexed by [`ViewKind::index`].
    pub(crate) slots: Vec<ViewSlot>,
    /// Views are copied straight into the swapchain (no textured egui quads to rasterise);
    /// false where the surface cannot be a copy destination of the views' format.
    pub(crate) direct: bool,
    pub(crate) camera: OrbitCamera,
    pub(crate) camera_generation: u64,
    pub(crate) anim_start: Instant,
    /// The frame's cost outside the views' redraws [ms], smoothed: the views get what is left
    /// of the frame target.
    pub(crate) frame_other_ms: f64,
}

impl ViewsState {
    pub(crate) fn new() -> ViewsState {
        ViewsState {
            slots: ViewKind::ALL.into_iter().map(ViewSlot::new).collect(),
            direct: false,
            camera: scenes::default_waterfall_camera(),
            camera_generation: 0,
            anim_start: Instant::now(),
            frame_other_ms: 10.0,
        }
    }
}

/// One view's offscreen target and what it last showed.
pub(crate) struct ViewSlot {
    pub(crate) kind: ViewKind,
    pub(crate) renderer: Option<SceneRenderer>,
    pub(crate) target: Option<OffscreenTarget>,
    pub(crate) texture: Option<egui::TextureId>,
    /// Size the layout asks for [px] and size of the target [px].
    pub(crate) want_px: [u32; 2],
    /// Top-left corner of the view in the window [px], where its target is copied.
    pub(crate) origin_px: [u32; 2],
    /// Laid out in this frame's UI pass (hidden or squeezed-out views are not copied).
    pub(crate) laid_out: bool,
    pub(crate) have_px: [u32; 2],
    pub(crate) shown: Shown,
    pub(crate) last_render: Option<Instant>,
    /// The last redraw's cost, its preparation and the GPU's work both [ms].
    pub(crate) last_render_ms: f64,
    /// The redraw cost, smoothed [ms] (None before the first).
    pub(crate) cost_ms: Option<f64>,
    /// Redraws so far.
    pub(crate) redraws: u64,
}

impl ViewSlot {
    pub(crate) fn new(kind: ViewKind) -> Self {
        ViewSlot {
            kind,
            renderer: None,
            target: None,
            texture: None,
            want_px: [0, 0],
            origin_px: [0, 0],
            laid_out: false,
            have_px: [0, 0],
            shown: Shown::NOTHING,
            last_render: None,
            last_render_ms: 0.0,
            cost_ms: None,
            redraws: 0,
        }
    }
}

/// What a view's texture shows: the snapshot's seq, generation and steadiness, and the key
/// (camera, animation frame, sweep) that also forces a re-render. Written as one, after a
/// redraw.
pub(crate) struct Shown {
    pub(crate) seq: u64,
    pub(crate) generation: u64,
    pub(crate) steady: bool,
    pub(crate) key: Option<ViewKey>,
}

impl Shown {
    /// Before the first redraw: no generation matches it.
    pub(crate) const NOTHING: Shown = Shown {
        seq: 0,
        generation: u64::MAX,
        steady: false,
        key: None,
    };
}

/// Everything besides the snapshot that a view's picture depends on, compared field by field:
/// a view is stale when its key differs from the one it was drawn with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ViewKey {
    /// The gear animation: its frame (one per render interval of wall time) and its style.
    Gears {
        anim_frame: u64,
        exaggeration: f64,
        time_dilation: f64,
    },
    /// The live waterfall: its rows (the snapshot's waterfall generation) and the camera.
    Waterfall {
        rows_generation: u64,
        camera_generation: u64,
    },
    /// The bifurcation: which sweep, its progress and the points published so far (they lag
    /// the progress counter).
    Bifurcation {
        sweep_generation: u64,
        points_done: usize,
        points_shown: usize,
    },
    /// The other views depend on the snapshot alone.
    SnapshotOnly,
}
