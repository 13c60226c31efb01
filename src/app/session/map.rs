//! The regime map as the window holds it: its settings, the background job, the finished and
//! the refining level, and what the map section says.

use crate::app::map_worker::{MapJob, MapLevel};
use crate::app::state::{sliders, speed_quantity, AppState};
use crate::app::sweep_worker::sweep_threads;
use gearscope_core::map::{Continuation, MapAxis, MapSpec};
use gearscope_core::params::{Params, Quantity, BACKLASH, OMEGA};
use gearscope_core::sweep::SweepSpec;
use std::sync::Arc;

/// The quantities the map's y axis can span for the set `p` (x is the speed): the other two
/// sliders, b and eᵣ for the gear pair, Fₐ and ζ (F and γ) for a reduced model.
pub(crate) fn map_y(p: &Params) -> [&'static Quantity; 2] {
    let [_, a, b] = sliders(p);
    [a, b]
}

/// The window's map settings (not saved with the app state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MapSettings {
    /// The y axis: b or e_r, one of [`map_y`] (x is ω); see [`MapSettings::y_for`].
    pub(crate) y: &'static Quantity,
    /// The finest grid is 2^(levels-1) times the coarse 8 × 6 one.
    pub(crate) levels: u32,
    pub(crate) colour_by_motion: bool,
    pub(crate) open: bool,
}

impl Default for MapSettings {
    fn default() -> Self {
        MapSettings {
            y: &BACKLASH,
            levels: 3,
            colour_by_motion: false,
            open: true,
        }
    }
}

impl MapSettings {
    /// The y axis for the set `p`: the one chosen, or `p`'s first where that is none of its
    /// (a set of the other kind was opened since).
    pub(crate) fn y_for(&self, p: &Params) -> &'static Quantity {
        let choices = map_y(p);
        if choices.contains(&self.y) {
            self.y
        } else {
            choices[0]
        }
    }

    /// The refinement levels: the speed (ω, or Ω) over its slider range × y over its slider
    /// range, 8 × 6 cells doubling per level, each cell a full case with the sweep's run
    /// rules and λ1.
    pub(crate) fn levels(&self, state: &AppState) -> Vec<MapSpec> {
        let s = state.sweep_spec();
        let y = self.y_for(&state.params);
        // Both axes are sliders, with a span in the registry.
        let (Some(ws), Some(ys)) = (speed_quantity(&state.params).span, y.span) else {
            return Vec::new();
        };
        let key = y.key;
        let y_from = if y.key == BACKLASH.key {
            ys.min.max(1e-6)
        } else {
            ys.min
        };
        (0..self.levels.clamp(1, 5))
            .map(|l| {
                let k = 1usize << l;
                MapSpec {
                    x: MapAxis {
                        key: OMEGA.key.into(),
                        from: ws.min,
                        to: ws.max,
                        n: 8 * k,
                        log: false,
                    },
                    y: MapAxis {
                        key: key.into(),
                        from: y_from,
                        to: ys.max,
                        n: 6 * k,
                        log: false,
                    },
                    continuation: Continuation::None,
                    run: SweepSpec {
                        lyapunov: Some(gearscope_core::lyapunov::LyapunovSettings {
                            exponents: 2,
                            ..Default::default()
                        }),
                        ..s.clone()
                    },
                }
            })
            .collect()
    }
}

#[derive(Default)]
pub(crate) struct MapState {
    pub(crate) settings: MapSettings,
    pub(crate) job: Option<MapJob>,
    /// The last level finished, and the level refining now.
    pub(crate) complete: Option<Arc<MapLevel>>,
    pub(crate) running: Option<Arc<MapLevel>>,
    pub(crate) message: String,
}

impl MapState {
    /// Starts the background regime map of the settings; false (with the reason in the
    /// message) if it cannot.
    pub(crate) fn start(&mut self, state: &AppState) -> bool {
        let job = MapJob::start(
            state.params.clone(),
            self.settings.levels(state),
            sweep_threads(),
        );
        let started = super::keep_started(&mut self.job, &mut self.message, "map", job);
        if started {
            self.settings.open = true;
        }
        started
    }

    /// Takes the job's latest snapshot (never waits) and ends the job when it is done.
    pub(crate) fn poll(&mut self) {
        let Some(job) = &self.job else { return };
        let Some(snap) = job.snapshot() else { return };
        if let Some(c) = &snap.complete {
            self.complete = Some(c.clone());
        }
        self.running = snap.running.clone();
        if snap.done {
            self.message = match snap.error {
                Some(e) => format!("stopped: {e}"),
                None => "finished".into(),
            };
            self.job = None;
            self.running = None;
        }
    }
}
