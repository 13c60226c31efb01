//! The app's state beyond the plain data of [`AppState`]: the simulation and sweep threads,
//! the views' slots, messages and edits. The panels read and edit it; it knows no GPU.

use super::live::{Command, LiveSim, Snapshot};
use super::script::{ScriptCommand, ScriptStep};
use super::state::{save_state, AppState, ExportRequest};
use super::sweep_worker::{sweep_threads, SweepJob, SweepOutcome, SweepStatus};
use super::ui_bench::Bench;
use super::views::ViewSlot;
use super::window::SIM_RESPAWNS;
use gearscope_render::OrbitCamera;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Everything but the window and the GPU: the UI reads and edits it.
pub(super) struct Core {
    pub(super) state: AppState,
    pub(super) state_file: Option<PathBuf>,
    pub(super) sim: LiveSim,
    /// Restarts of a simulation thread that died (see `keep_sim_alive`).
    pub(super) sim_respawns: u32,
    pub(super) generation: u64,
    pub(super) snapshot: Option<Arc<Snapshot>>,
    pub(super) paused: bool,
    pub(super) views: Vec<ViewSlot>,
    /// Views are copied straight into the swapchain (no textured egui quads to rasterise);
    /// false where the surface cannot be a copy destination of the views' format.
    pub(super) direct_views: bool,
    pub(super) camera: OrbitCamera,
    pub(super) camera_generation: u64,
    pub(super) anim_start: Instant,
    /// The frame's cost outside the views' redraws [ms], smoothed: the views get what is left
    /// of the frame target.
    pub(super) frame_other_ms: f64,
    pub(super) sweep_job: Option<SweepJob>,
    pub(super) sweep_outcome: Option<Arc<SweepOutcome>>,
    /// The sweep before it (drawn under it when it swept the same parameter).
    pub(super) sweep_previous: Option<Arc<SweepOutcome>>,
    pub(super) sweep_generation: u64,
    pub(super) sweep_message: String,
    /// The regime map: its settings, background job, finished and refining levels.
    pub(super) map: super::map_panel::MapSettings,
    pub(super) map_job: Option<super::map_worker::MapJob>,
    pub(super) map_complete: Option<Arc<super::map_worker::MapLevel>>,
    pub(super) map_running: Option<Arc<super::map_worker::MapLevel>>,
    pub(super) map_message: String,
    /// Typed text of the value fields (kept while a field is being edited).
    pub(super) edits: HashMap<String, String>,
    /// The last error of each field, shown below it.
    pub(super) field_errors: HashMap<String, String>,
    pub(super) messages: Vec<String>,
    pub(super) params_path_text: String,
    pub(super) confirm_overwrite: Option<PathBuf>,
    /// Exports asked for, done after the UI pass with the GPU at hand.
    pub(super) exports: Vec<ExportRequest>,
    /// Exports a script asked for, done after the UI pass (a failure fails the run).
    pub(super) scripted_exports: Vec<ExportRequest>,
    /// What a script asked for and could not get (exit non-zero at the end).
    pub(super) script_failures: Vec<String>,
    pub(super) frame: u64,
    pub(super) frame_times_ms: Vec<f64>,
    pub(super) bench: Bench,
}

impl Core {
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
        self.generation += 1;
        self.sim.send(Command::SetParams {
            params: Box::new(self.state.params.clone()),
            omega: self.state.omega,
            generation: self.generation,
        });
    }

    /// Restarts the simulation thread (from rest) if it has died on a bug, at most
    /// [`SIM_RESPAWNS`] times, and says so; the views would otherwise freeze on its last picture.
    pub(super) fn keep_sim_alive(&mut self) {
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
                self.apply_lyapunov();
            }
            Err(e) => self.push_message(format!("the simulation thread stopped: {e}")),
        }
        if self.sim_respawns == SIM_RESPAWNS && self.sim.has_stopped() {
            self.push_message("the simulation thread keeps stopping; not restarting it again");
        }
    }

    /// Switches the live λ1 on or off as the state says.
    pub(super) fn apply_lyapunov(&mut self) {
        self.sim.send(Command::SetLyapunov(self.state.lyapunov));
    }

    pub(super) fn restart(&mut self) {
        self.generation += 1;
        self.sim.send(Command::Restart {
            generation: self.generation,
        });
    }

    pub(super) fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        self.sim.send(if self.paused {
            Command::Pause
        } else {
            Command::Resume
        });
    }

    pub(super) fn save_state(&mut self) {
        if let Some(path) = &self.state_file {
            if let Err(e) = save_state(path, &self.state) {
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
                    if self.start_sweep() {
                        eprintln!("gearscope gui: frame {}: started the sweep", self.frame);
                    } else {
                        let why = format!(
                            "frame {}: the sweep did not start: {}",
                            self.frame, self.sweep_message
                        );
                        self.push_message(format!("script: {why}"));
                        self.script_failures.push(why);
                    }
                }
                ScriptCommand::StartMap => {
                    if self.start_map() {
                        eprintln!("gearscope gui: frame {}: started the map", self.frame);
                    } else {
                        let why = format!(
                            "frame {}: the map did not start: {}",
                            self.frame, self.map_message
                        );
                        self.push_message(format!("script: {why}"));
                        self.script_failures.push(why);
                    }
                }
                ScriptCommand::Export(r) => {
                    self.scripted_exports.push(*r);
                    eprintln!("gearscope gui: frame {}: {item}", self.frame);
                }
                ScriptCommand::Pause | ScriptCommand::Play => {
                    if self.paused != (*command == ScriptCommand::Pause) {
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
    pub(super) fn start_sweep(&mut self) -> bool {
        if let Err(e) = self.state.check_sweep() {
            self.sweep_message = e.to_string();
            return false;
        }
        let spec = self.state.sweep_spec();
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

    /// Starts the background regime map of the map settings; false (with the reason in
    /// `map_message`) if it cannot.
    pub(super) fn start_map(&mut self) -> bool {
        match super::map_worker::MapJob::start(
            self.state.params.clone(),
            super::map_panel::levels(self),
            sweep_threads(),
        ) {
            Ok(job) => {
                self.map_job = Some(job);
                self.map.open = true;
                self.map_message = "running…".into();
                true
            }
            Err(e) => {
                self.map_message = format!("cannot start the map thread: {e}");
                false
            }
        }
    }

    pub(super) fn poll_sweep(&mut self) {
        let Some(job) = &self.sweep_job else { return };
        match job.take_status() {
            SweepStatus::Running { .. } => {}
            SweepStatus::Finished(o) => {
                self.sweep_message = format!("{} points in {:.1} s", o.points.len(), o.elapsed_s);
                self.sweep_previous = self.sweep_outcome.replace(o);
                self.sweep_generation += 1;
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
