//! The live simulation thread: owns a [`LiveRun`] (core), steps it in short chunks, applies
//! the UI's commands between chunks and publishes the newest [`Snapshot`] through a
//! latest-value slot that the UI only ever reads with `try_lock`, so the UI never waits for
//! the simulation.

pub use gearscope_core::live::{LiveRun, Snapshot, WaterfallRow};
use gearscope_core::params::Params;
use gearscope_core::solver::IntegratorSettings;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Commands to the simulation thread.
#[derive(Debug, Clone)]
pub enum Command {
    /// Continue from the current state with new parameters / speed (forcing re-phased).
    SetParams {
        /// Boxed: the parameter set is large beside the other commands.
        params: Box<Params>,
        omega: f64,
        generation: u64,
    },
    /// Restart from rest with the current parameters.
    Restart {
        generation: u64,
    },
    Pause,
    Resume,
    /// While paused: advance one driving-gear revolution.
    Step,
    /// New integrator, requested step [s] or tolerance (continues from the current state).
    SetIntegrator {
        settings: IntegratorSettings,
        generation: u64,
    },
    /// Measure λ1 along the run (or stop measuring it).
    SetLyapunov(bool),
    Shutdown,
}

/// Wall time of one stepping chunk: commands are looked at in between.
const CHUNK: Duration = Duration::from_millis(3);
/// Snapshots are published at most this often.
const PUBLISH_EVERY: Duration = Duration::from_millis(15);

/// The latest-value slot: the simulation replaces the Arc under a lock held for a pointer
/// swap; the UI reads with `try_lock` and keeps its previous snapshot when that fails.
#[derive(Clone, Default)]
pub struct LatestSlot(Arc<Mutex<Option<Arc<Snapshot>>>>);

impl LatestSlot {
    fn publish(&self, s: Arc<Snapshot>) {
        // A poisoned lock only means a reader panicked mid-clone; the value is still an Arc.
        match self.0.lock() {
            Ok(mut g) => *g = Some(s),
            Err(p) => *p.into_inner() = Some(s),
        }
    }
    /// The newest snapshot if the slot is free right now (never blocks).
    pub fn try_latest(&self) -> Option<Arc<Snapshot>> {
        self.0.try_lock().ok().and_then(|g| g.clone())
    }
}

/// Handle of the running simulation thread.
pub struct LiveSim {
    tx: Sender<Command>,
    slot: LatestSlot,
    handle: Option<JoinHandle<()>>,
}

impl LiveSim {
    /// Starts the thread from rest.
    pub fn spawn(
        params: Params,
        omega: f64,
        integrator: IntegratorSettings,
    ) -> std::io::Result<LiveSim> {
        let (tx, rx) = mpsc::channel();
        let slot = LatestSlot::default();
        let thread_slot = slot.clone();
        let handle = std::thread::Builder::new()
            .name("gearscope-sim".into())
            .spawn(move || {
                super::priority::lower_current_thread();
                let mut sim = LiveRun::new(params, omega, integrator, 0);
                run_loop(&mut sim, &rx, &thread_slot);
            })?;
        Ok(LiveSim {
            tx,
            slot,
            handle: Some(handle),
        })
    }

    /// Sends a command; false if the thread has gone (it then cannot be helped here).
    pub fn send(&self, c: Command) -> bool {
        self.tx.send(c).is_ok()
    }

    pub fn try_latest(&self) -> Option<Arc<Snapshot>> {
        self.slot.try_latest()
    }

    /// True once the thread has stopped (it only stops on shutdown or on a bug), so the UI can
    /// say so instead of showing the last picture as if it were live.
    pub fn has_stopped(&self) -> bool {
        self.handle.as_ref().is_none_or(|h| h.is_finished())
    }
}

impl Drop for LiveSim {
    fn drop(&mut self) {
        let _ = self.tx.send(Command::Shutdown);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// Applies one command; false on shutdown.
fn handle(run: &mut LiveRun, c: Command) -> bool {
    match c {
        Command::SetParams {
            params,
            omega,
            generation,
        } => run.set_params(*params, omega, generation),
        Command::Restart { generation } => run.restart(generation),
        Command::Pause => run.set_paused(true),
        Command::Resume => run.set_paused(false),
        Command::Step => {
            run.set_paused(true);
            run.advance_revolution();
        }
        Command::SetIntegrator {
            settings,
            generation,
        } => run.set_integrator(settings, generation),
        Command::SetLyapunov(on) => run.set_lyapunov(on),
        Command::Shutdown => return false,
    }
    true
}

/// The thread's loop: commands, a chunk of steps, a snapshot now and then.
fn run_loop(run: &mut LiveRun, rx: &Receiver<Command>, slot: &LatestSlot) {
    run.start_clock();
    let mut last_publish: Option<Instant> = None;
    loop {
        let mut changed = false;
        // Paused or diverged: sleep on the channel instead of spinning.
        let idle = run.is_paused() || run.diverged().is_some();
        let first = if idle {
            match rx.recv_timeout(Duration::from_millis(50)) {
                Ok(c) => Some(c),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        } else {
            match rx.try_recv() {
                Ok(c) => Some(c),
                Err(mpsc::TryRecvError::Empty) => None,
                Err(mpsc::TryRecvError::Disconnected) => return,
            }
        };
        if let Some(c) = first {
            changed = true;
            if !handle(run, c) {
                return;
            }
            // Take every queued command now: only the last setting matters.
            while let Ok(c) = rx.try_recv() {
                if !handle(run, c) {
                    return;
                }
            }
        }
        if !(run.is_paused() || run.diverged().is_some()) {
            let chunk_start = Instant::now();
            while chunk_start.elapsed() < CHUNK && run.diverged().is_none() {
                run.advance(256);
            }
        }
        let due = last_publish.is_none_or(|t| t.elapsed() >= PUBLISH_EVERY);
        if due || changed {
            slot.publish(Arc::new(run.snapshot()));
            last_publish = Some(Instant::now());
        }
    }
}
