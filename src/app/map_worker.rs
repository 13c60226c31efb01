//! Background regime maps for the window: [`gearscope_core::map::run_units`] on a thread of its
//! own, coarse grid first, then finer ones, publishing the cells as they finish (the UI reads
//! the latest snapshot without ever waiting on the thread).

use gearscope_core::map::{self, MapSpec};
use gearscope_core::params::Params;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// What the window draws of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct MapCell {
    pub x: f64,
    pub y: f64,
    pub impact: String,
    pub motion: String,
    pub lle_per_s: Option<f64>,
    pub rms_delta_m: Option<f64>,
    pub diverged: bool,
}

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
    cancel: Arc<AtomicBool>,
    progress: Arc<AtomicUsize>,
    total: usize,
    shared: Arc<Mutex<MapSnapshot>>,
    handle: Option<std::thread::JoinHandle<()>>,
}

/// Parses one row of `map.csv` (the columns of [`MapSpec::header`]).
fn parse_cell(spec: &MapSpec, row: &str) -> Option<(usize, MapCell)> {
    let f: Vec<&str> = row.split(',').collect();
    let header = spec.header();
    let names: Vec<&str> = header.split(',').collect();
    let col = |n: &str| {
        names
            .iter()
            .position(|c| *c == n)
            .and_then(|i| f.get(i).copied())
    };
    let num = |n: &str| col(n).and_then(|s| s.parse::<f64>().ok());
    Some((
        col("cell")?.parse().ok()?,
        MapCell {
            x: f.get(3)?.parse().ok()?,
            y: f.get(4)?.parse().ok()?,
            impact: col("impact")?.to_string(),
            motion: col("motion")?.to_string(),
            lle_per_s: num("lle"),
            rms_delta_m: num("rms_delta"),
            diverged: col("diverged")? == "true",
        },
    ))
}

impl MapJob {
    /// Runs `levels` (coarse to fine) one after the other with `threads` threads.
    pub fn start(params: Params, levels: Vec<MapSpec>, threads: usize) -> std::io::Result<MapJob> {
        let cancel = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(AtomicUsize::new(0));
        let total = levels.iter().map(|l| l.cells()).sum();
        let shared = Arc::new(Mutex::new(MapSnapshot::default()));
        let (c2, p2, s2) = (cancel.clone(), progress.clone(), shared.clone());
        let handle = std::thread::Builder::new()
            .name("gearscope-map".into())
            .spawn(move || {
                super::priority::lower_current_thread();
                let publish = |f: &dyn Fn(&mut MapSnapshot)| match s2.lock() {
                    Ok(mut g) => f(&mut g),
                    Err(p) => f(&mut p.into_inner()),
                };
                let run = || -> Result<(), String> {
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
                            Some(&c2),
                            &|| {
                                p2.fetch_add(1, Ordering::Relaxed);
                            },
                            &mut |rows| {
                                for (_, r) in rows {
                                    if let Some((c, cell)) = parse_cell(spec, r) {
                                        level.cells[c] = Some(cell);
                                    }
                                }
                                let snap = Arc::new(level.clone());
                                publish(&|s| s.running = Some(snap.clone()));
                                Ok(())
                            },
                        )
                        .map_err(|e| e.to_string())?;
                        let done = Arc::new(level);
                        publish(&|s| {
                            s.complete = Some(done.clone());
                            s.running = None;
                        });
                    }
                    Ok(())
                };
                let guarded = || {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run))
                        .unwrap_or_else(|p| Err(super::sweep_worker::panic_message(&*p)))
                };
                let out = match rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.max(1))
                    .thread_name(|i| format!("gearscope-map-{i}"))
                    .start_handler(|_| super::priority::lower_current_thread())
                    .build()
                {
                    Ok(pool) => pool.install(guarded),
                    Err(_) => guarded(),
                };
                publish(&|s| {
                    s.done = true;
                    s.error = out.clone().err();
                });
            })?;
        Ok(MapJob {
            cancel,
            progress,
            total,
            shared,
            handle: Some(handle),
        })
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Cells done and in all levels.
    pub fn progress(&self) -> (usize, usize) {
        (
            self.progress.load(Ordering::Relaxed).min(self.total),
            self.total,
        )
    }

    /// The latest snapshot; None while the slot is busy (never blocks).
    pub fn snapshot(&self) -> Option<MapSnapshot> {
        self.shared.try_lock().ok().map(|g| g.clone())
    }
}

impl Drop for MapJob {
    fn drop(&mut self) {
        self.cancel();
        drop(self.handle.take());
    }
}
