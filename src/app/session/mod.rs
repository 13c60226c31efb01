//! The app's state beyond the plain data of [`AppState`], one struct a concern: the live
//! simulation, the background sweep and regime map, the views' slots, the value fields, the
//! exports and parameter file, the diagnostics. The panels read and edit it; it knows no
//! panel, and draws nothing (the views' slots only hold their targets).

mod diagnostics;
mod fields;
mod files;
mod map;
mod simulation;
mod sweep;
mod views;

pub(crate) use diagnostics::BenchPhase;
pub(crate) use map::map_y;
pub(crate) use views::{Shown, ViewKey, ViewSlot};

use super::live::{Command, LiveSim};
use super::script::{ScriptCommand, ScriptStep};
use super::state::{save_state, AppState};
use anyhow::{Context as _, Result};
use diagnostics::{Bench, Diagnostics};
use fields::FieldState;
use files::{ExportState, ParamFileState};
use map::MapState;
use simulation::{SimState, SIM_RESPAWNS};
use std::path::PathBuf;
use sweep::SweepState;
use views::ViewsState;

/// Everything but the window and the GPU: the UI reads and edits it.
pub(super) struct Core {
    pub(super) state: AppState,
    /// Where the state is remembered (None: not remembered).
    pub(super) state_file: Option<PathBuf>,
    pub(super) sim: SimState,
    pub(super) views: ViewsState,
    pub(super) sweep: SweepState,
    pub(super) map: MapState,
    pub(super) fields: FieldState,
    pub(super) param_file: ParamFileState,
    pub(super) exports: ExportState,
    /// What a script asked for and could not get (exit non-zero at the end).
    pub(super) script_failures: Vec<String>,
    pub(super) messages: Vec<String>,
    pub(super) frame: u64,
    pub(super) diag: Diagnostics,
}

impl Core {
    /// The session of a window opening on `state`: the simulation thread started, `messages`
    /// shown (e.g. a corrupt state file), and the `--bench-ui` run armed where `bench`.
    pub(super) fn new(
        state: AppState,
        state_file: Option<PathBuf>,
        messages: &[String],
        bench: bool,
    ) -> Result<Core> {
        let live = LiveSim::spawn(state.params.clone(), state.omega, state.integrator())
            .context("cannot start the simulation thread")?;
        let path_text = state
            .last_params_file
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "params.toml".into());
        let mut core = Core {
            state,
            state_file,
            sim: SimState::new(live),
            views: ViewsState::new(),
            sweep: SweepState::default(),
            map: MapState::default(),
            fields: FieldState::default(),
            param_file: ParamFileState {
                path_text,
                confirm_overwrite: None,
            },
            exports: ExportState::default(),
            script_failures: Vec::new(),
            messages: Vec::new(),
            frame: 0,
            diag: Diagnostics {
                frame_times_ms: Vec::new(),
                bench: Bench {
                    enabled: bench,
                    ..Bench::default()
                },
            },
        };
        for m in messages {
            core.push_message(m.clone());
        }
        if core.state.lyapunov {
            core.apply_lyapunov();
        }
        Ok(core)
    }

    pub(super) fn push_message(&mut self, m: impl Into<String>) {
        let m = m.into();
        eprintln!("gearscope: {m}");
        self.messages.push(m);
        if self.messages.len() > 6 {
            self.messages.remove(0);
        }
    }

    /// Sends the current parameters to the simulation (continuing from its state).
    pub(super) fn apply_params(&mut self) {
        self.sim.generation += 1;
        self.sim.live.send(Command::SetParams {
            params: Box::new(self.state.params.clone()),
            omega: self.state.omega,
            generation: self.sim.generation,
        });
    }

    /// Takes a new parameter set (a file opened, a built-in set, a preset's gear pair): the
    /// state takes it ([`AppState::use_params`]) and the simulation continues with it, with
    /// the step it now asks for (a set of the other kind starts from rest).
    pub(super) fn use_params(&mut self, p: gearscope_core::params::Params) {
        self.state.use_params(p);
        self.apply_set_and_step();
    }

    /// Sends the parameters, then the integrator (whose step depends on the kind of set).
    pub(super) fn apply_set_and_step(&mut self) {
        self.apply_params();
        self.sim.generation += 1;
        self.sim.live.send(Command::SetIntegrator {
            settings: self.state.integrator(),
            generation: self.sim.generation,
        });
    }

    /// Restarts the simulation thread (from rest) if it has died on a bug, at most
    /// [`SIM_RESPAWNS`] times, and says so; the views would otherwise freeze on its last picture.
    pub(super) fn keep_sim_alive(&mut self) {
        if !self.sim.live.has_stopped() || self.sim.respawns >= SIM_RESPAWNS {
            return;
        }
        self.sim.respawns += 1;
        match LiveSim::spawn(
            self.state.params.clone(),
            self.state.omega,
            self.state.integrator(),
        ) {
            Ok(sim) => {
                self.sim.live = sim;
                self.push_message(
                    "the simulation thread stopped unexpectedly (details in the terminal); \
                     restarted it from rest",
                );
                self.restart();
                self.apply_lyapunov();
            }
            Err(e) => self.push_message(format!("the simulation thread stopped: {e}")),
        }
        if self.sim.respawns == SIM_RESPAWNS && self.sim.live.has_stopped() {
            self.push_message("the simulation thread keeps stopping; not restarting it again");
        }
    }

    /// Switches the live λ1 on or off as the state says.
    pub(super) fn apply_lyapunov(&mut self) {
        self.sim
            .live
            .send(Command::SetLyapunov(self.state.lyapunov));
    }

    pub(super) fn restart(&mut self) {
        self.sim.generation += 1;
        self.sim.live.send(Command::Restart {
            generation: self.sim.generation,
        });
    }

    pub(super) fn toggle_pause(&mut self) {
        self.sim.paused = !self.sim.paused;
        self.sim.live.send(if self.sim.paused {
            Command::Pause
        } else {
            Command::Resume
        });
    }

    pub(super) fn save_state(&mut self) {
        if let Some(path) = &self.state_file {
            // The gear pair's settings: a reduced set is never remembered.
            if let Err(e) = save_state(path, &self.state.remembered()) {
                eprintln!(
                    "gearscope: cannot save the window state to {}: {e}",
                    path.display()
                );
            }
        }
    }

    /// Runs one script step's commands; parameters go to the simulation.
    pub(super) fn apply_script(&mut self, step: &ScriptStep) {
        let integrator_before = self.state.integrator();
        let (params_before, omega_before) = (self.state.params.clone(), self.state.omega);
        let lyapunov_before = self.state.lyapunov;
        for (command, item) in step.commands.iter().zip(&step.items) {
            match command {
                ScriptCommand::StartSweep => {
                    let started = self.sweep.start(&self.state);
                    self.script_started("sweep", started, self.sweep.message.clone());
                }
                ScriptCommand::StartMap => {
                    let started = self.map.start(&self.state);
                    self.script_started("map", started, self.map.message.clone());
                }
                ScriptCommand::Export(r) => {
                    self.exports.scripted.push(*r);
                    eprintln!("gearscope gui: frame {}: {item}", self.frame);
                }
                ScriptCommand::Pause | ScriptCommand::Play => {
                    if self.sim.paused != (*command == ScriptCommand::Pause) {
                        self.toggle_pause();
                    }
                    eprintln!("gearscope gui: frame {}: {item}", self.frame);
                }
                ScriptCommand::Assign(a) => match self.state.apply_assignment(a) {
                    Ok(()) => eprintln!("gearscope gui: frame {}: applied {a}", self.frame),
                    Err(e) => {
                        self.push_message(format!("script: {e}"));
                        self.script_failures
                            .push(format!("frame {}: {item}: {e}", self.frame));
                    }
                },
            }
        }
        if self.state.lyapunov != lyapunov_before {
            self.apply_lyapunov();
        }
        // Only what the simulation runs restarts its analysis (not sweep or export settings).
        let integrator = self.state.integrator();
        if integrator != integrator_before {
            self.sim.generation += 1;
            self.sim.live.send(Command::SetIntegrator {
                settings: integrator,
                generation: self.sim.generation,
            });
        }
        if self.state.params != params_before || self.state.omega != omega_before {
            self.apply_params();
        }
    }

    /// Says whether a scripted sweep or map (`what`) started; one that did not, with the
    /// job's `message`, fails the script.
    fn script_started(&mut self, what: &str, started: bool, message: String) {
        if started {
            eprintln!("gearscope gui: frame {}: started the {what}", self.frame);
        } else {
            let why = format!("frame {}: the {what} did not start: {message}", self.frame);
            self.push_message(format!("script: {why}"));
            self.script_failures.push(why);
        }
    }
}

/// Keeps a background job that started (the message then says it runs); else says why not
/// in the message. Whether it started.
fn keep_started<J>(
    slot: &mut Option<J>,
    message: &mut String,
    what: &str,
    started: std::io::Result<J>,
) -> bool {
    match started {
        Ok(job) => {
            *slot = Some(job);
            *message = "running…".into();
            true
        }
        Err(e) => {
            *message = format!("cannot start the {what} thread: {e}");
            false
        }
    }
}
