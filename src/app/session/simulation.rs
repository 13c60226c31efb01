//! The live simulation as the window holds it: its thread, the generation of the settings it
//! was last sent, its latest snapshot and whether it is paused.

use crate::app::live::{LiveSim, Snapshot};
use std::sync::Arc;

/// How often a simulation thread that died is restarted before the app gives up on it.
pub(crate) const SIM_RESPAWNS: u32 = 3;

pub(crate) struct SimState {
    pub(crate) live: LiveSim,
    /// Restarts of a simulation thread that died (see `Core::keep_sim_alive`).
    pub(crate) respawns: u32,
    pub(crate) generation: u64,
    pub(crate) snapshot: Option<Arc<Snapshot>>,
    pub(crate) paused: bool,
}

impl SimState {
    pub(crate) fn new(live: LiveSim) -> SimState {
        SimState {
            live,
            respawns: 0,
            generation: 0,
            snapshot: None,
            paused: false,
        }
    }
}
