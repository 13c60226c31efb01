//! Background regime maps for the window: [`gearscope_core::map::run_units`] as a
//! [`BackgroundJob`] (a thread of its own with a small rayon pool), coarse grid first, then
//! finer ones, publishing the cells as they finish (the UI reads the latest snapshot without
//! ever waiting on the thread).

use super::background::BackgroundJob;
use gearscope_core::map::{self, MapCell, MapSpec};
use gearscope_core::params::Params;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

/// One level of the refinement: its grid and the cells finished so far (row-major).
#[derive(Debug, Clone)]
pub struct MapLevel {
    pub spec: MapSpec,
    pub cells: Vec<Option<MapCell>>,
}

/// The map as far as it has got: the finished levels' last one and the level running now.
#[derive(Debug, Clone, Default)]
pub struct MapSnapshot {
    pub complete: Option<Arc<MapLevel>>,
    pub running: Option<Arc<MapLevel>>,
    pub error: Option<String>,
    pub done: bool,
}

/// A map refining in the background.
pub struct MapJob {
    job: BackgroundJob<Mutex<MapSnapshot>>,
}

/// Changes the snapshot under its lock (a poisoned lock too: the map goes on).
fn publish(shared: &Mutex<MapSnapshot>, f: &dyn Fn(&mut MapSnapshot)) {
    match shared.lock() {
        Ok(mut g) => f(&mut g),
        Err(p) => f(&mut p.into_inner()),
    }
}

impl MapJob {
    /// Runs `levels` (coarse to fine) one after the other with `threads` threads.
    pub fn start(params: Params, levels: Vec<MapSpec>, threads: usize) -> std::io::Result<MapJob> {
        let total = levels.iter().map(|l| l.cells()).sum();
        let job = BackgroundJob::start(
            "gearscope-map",
            threads,
            total,
            Mutex::new(MapSnapshot::default()),
            move |w| -> Result<(), String> {
                for spec in &levels {
                    let mut level = MapLevel {
                        spec: spec.clone(),
                        cells: vec![None; spec.cells()],
                    };
                    spec.validate(&params, true).map_err(|e| e.to_string())?;
                    map::run_units(
                        &params,
                        spec,
                        &spec.units(),
                        Some(&w.cancel),
                        &|| {
                            w.progress.fetch_add(1, Ordering::Relaxed);
                        },
                        &mut |cells| {
                            for cell in cells {
                                level.cells[cell.cell] = Some(cell.clone());
                            }
                            let snap = Arc::new(level.clone());
                            publish(&w.shared, &|s| s.running = Some(snap.clone()));
                            Ok(())
                        },
                    )
                    .map_err(|e| e.to_string())?;
                    let done = Arc::new(level);
                    publish(&w.shared, &|s| {
                        s.complete = Some(done.clone());
                        s.running = None;
                    });
                }
                Ok(())
            },
            |w, out: Result<Result<(), String>, String>| {
                // A panic (a bug) stops the map with its message.
                let out = out.unwrap_or_else(Err);
                publish(&w.shared, &|s| {
                    s.done = true;
                    s.error = out.clone().err();
                });
            },
        )?;
        Ok(MapJob { job })
    }

    pub fn cancel(&self) {
        self.job.cancel();
    }

    /// Cells done and in all levels.
    pub fn progress(&self) -> (usize, usize) {
        self.job.progress()
    }

    /// The latest snapshot; None while the slot is busy (never blocks).
    pub fn snapshot(&self) -> Option<MapSnapshot> {
        self.job.shared().try_lock().ok().map(|g| g.clone())
    }
}
