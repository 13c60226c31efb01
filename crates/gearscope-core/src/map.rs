//! Regime maps: a grid over two parameters (ω or any numeric parameter key), every cell a full
//! case with the sweep's run rules, classified by impact type, period and motion type.
//!
//! Design:
//! - A [`MapSpec`] is the grid and the run rules; its identity ([`MapSpec::id`], with the
//!   parameters and the version) names everything written for it, so parts of different specs
//!   are never mixed.
//! - The work comes in units: a cell, or, when cells are continued from their neighbour along
//!   x, a whole row. [`shard_units`] deals units to N shards by expected cost (longest first,
//!   to the least loaded shard), the same way on every machine.
//! - Each cell's result ([`MapCell`]) is a pure function of the cell: the lockstep kernel's
//!   results do not depend on the other cases of a batch, so a shard, a resumed run and a
//!   single run find the same cell. Cells are typed here; `map.csv` and the journals' rows are
//!   written and read in [`crate::output::map_table`]. A killed run leaves whole rows in its
//!   journal (a torn last line is ignored), and the next run computes only what is missing.
//!   [`merge_cells`] orders the cells, so `map.csv` is byte-identical however it was computed.

use crate::analysis::{DeltaStats, Impact};
use crate::lyapunov::MotionClass;
use crate::params::{echo_f64, Params};
use crate::sim::Signal;
use crate::sweep::{
    range_finite_fault, run_chain, run_independent, swept_key_fault, PointCase, SweepError,
    SweepPoint, SweepSpec, OMEGA,
};
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicBool;

/// Cells a map may have without `--force` (300 × 300: about 11 min on 2 cores at the default
/// run length without λ1, far more with long runs or small steps) and at all.
pub const DEFAULT_MAX_CELLS: usize = 90_000;
pub const MAX_CELLS: usize = 4_000_000;

/// One axis of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapAxis {
    /// `omega` or a numeric parameter key such as `mesh.b`.
    pub key: String,
    pub from: f64,
    pub to: f64,
    pub n: usize,
    /// Geometric spacing (log axis).
    pub log: bool,
}

impl MapAxis {
    /// The axis values, from `from` to `to`.
    pub fn values(&self) -> Vec<f64> {
        let n = self.n.max(1);
        (0..n)
            .map(|i| {
                if n == 1 {
                    return self.from;
                }
                let f = i as f64 / (n - 1) as f64;
                if i == n - 1 {
                    self.to
                } else if self.log {
                    self.from * (self.to / self.from).powf(f)
                } else {
                    self.from + (self.to - self.from) * f
                }
            })
            .collect()
    }

    fn validate(&self, which: &'static str) -> Result<(), MapError> {
        let bad = |what: &str, value: String, allowed: &str| {
            Err(MapError::OutOfRange {
                name: format!("{which}{what}"),
                value,
                allowed: allowed.into(),
            })
        };
        if let Some((key, allowed, unknown)) = swept_key_fault(&self.key) {
            if unknown {
                return Err(MapError::Sweep(SweepError::UnknownKey {
                    name: which.into(),
                    key,
                    allowed,
                }));
            }
            return bad("", key, allowed);
        }
        if self.n == 0 || self.n > 10_000 {
            return bad("-n", self.n.to_string(), "1 to 10000 values");
        }
        if let Some((value, allowed)) = range_finite_fault(self.from, self.to) {
            return bad("-from/-to", value, allowed);
        }
        if self.from > self.to || (self.n > 1 && self.from == self.to) {
            return bad(
                "-from/-to",
                format!("{} .. {}", echo_f64(self.from), echo_f64(self.to)),
                "from < to (an empty or inverted range is refused; one value: n = 1)",
            );
        }
        if self.log && !(self.from > 0.0) {
            return bad(
                "-from",
                echo_f64(self.from),
                "a value > 0 on a log axis (it cannot pass through zero)",
            );
        }
        Ok(())
    }
}

/// Continuation of the cells along x.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Continuation {
    /// Every cell from rest.
    None,
    /// Each cell from the final state of its neighbour at the next lower x.
    Up,
    /// Each cell from its neighbour at the next higher x.
    Down,
}

/// A map: its grid and its cells' run rules.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapSpec {
    pub x: MapAxis,
    pub y: MapAxis,
    pub continuation: Continuation,
    /// The run rules of every cell (run length, integrator, λ, analysis); its swept name and
    /// range are not used.
    pub run: SweepSpec,
}

#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: String,
        value: String,
        allowed: String,
    },
    #[error(
        "the map has {cells} cells ({nx} × {ny}), more than {limit}: at about {hours:.1} h on \
         this machine's cores, pass --force if that is meant (or use --shard / gearscope slurm)"
    )]
    TooManyCells {
        cells: usize,
        nx: usize,
        ny: usize,
        limit: usize,
        hours: f64,
    },
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error("{0}")]
    Parts(String),
}

/// Signals whose RMS each cell reports.
pub const RMS_SIGNALS: [Signal; 4] = [Signal::Y1, Signal::Theta1, Signal::Delta, Signal::Fm];

impl MapSpec {
    /// Cells in the grid.
    pub fn cells(&self) -> usize {
        self.x.n * self.y.n
    }

    /// (ix, iy) of cell `c` (cells are numbered row by row: c = iy · nx + ix).
    pub fn cell_xy(&self, c: usize) -> (usize, usize) {
        (c % self.x.n, c / self.x.n)
    }

    /// The spec's identity: FNV-1a 64 of the spec, the parameters and the version, 16 hex
    /// digits.
    pub fn id(&self, base: &Params) -> String {
        let text = serde_json::json!({
            "spec": self,
            "params": base.to_toml_string(),
            "version": env!("CARGO_PKG_VERSION"),
        })
        .to_string();
        format!("{:016x}", crate::files::Fnv1a64::of(text.as_bytes()))
    }

    /// Checks everything before any work: the axes, the size, the run rules, and every cell's
    /// parameters (so no cell is refused half-way through).
    pub fn validate(&self, base: &Params, allow_large: bool) -> Result<(), MapError> {
        self.x.validate("x")?;
        self.y.validate("y")?;
        if self.x.key == self.y.key {
            return Err(MapError::OutOfRange {
                name: "y".into(),
                value: self.y.key.clone(),
                allowed: "a key other than x's".into(),
            });
        }
        let cells = self.cells();
        let limit = if allow_large {
            MAX_CELLS
        } else {
            DEFAULT_MAX_CELLS
        };
        if cells > limit {
            let steps: f64 = (0..cells.min(100_000))
                .map(|c| self.expected_cost(base, c))
                .sum::<f64>()
                * (cells as f64 / cells.min(100_000) as f64);
            return Err(MapError::TooManyCells {
                cells,
                nx: self.x.n,
                ny: self.y.n,
                limit,
                // Measured: about 8e7 lane-steps/s on 2 cores (README "Regime maps").
                hours: steps / 8e7 / 3600.0,
            });
        }
        // The run rules as a one-point sweep, then every cell's parameters.
        let probe = SweepSpec {
            param: OMEGA.into(),
            from: self.run.omega,
            to: self.run.omega,
            points: 1,
            ..self.run.clone()
        };
        probe.validate(base)?;
        for c in 0..cells {
            let case = self.case(base, c)?;
            probe_case(&self.run, &case)?;
        }
        Ok(())
    }

    /// Cells run at once: [`BATCH_CELLS`], fewer if their steady windows, all held until
    /// their queues end, would pass the memory limit (at least one: a cell alone is checked
    /// by [`MapSpec::validate`]).
    pub fn batch_cells(&self, base: &Params) -> Result<usize, MapError> {
        let mut largest = 0.0f64;
        for c in 0..self.cells() {
            largest = largest.max(self.run.case_memory_bytes(&self.case(base, c)?)?);
        }
        let fit = (self.run.limits.max_memory_bytes / largest.max(1.0)).floor() as usize;
        Ok(fit.clamp(1, BATCH_CELLS))
    }

    /// The case of cell `c`.
    pub fn case(&self, base: &Params, c: usize) -> Result<PointCase, MapError> {
        let (ix, iy) = self.cell_xy(c);
        let (xv, yv) = (self.x.values()[ix], self.y.values()[iy]);
        let mut point = crate::params::OperatingPoint {
            params: base.clone(),
            omega: self.run.omega,
        };
        for (key, v) in [(&self.x.key, xv), (&self.y.key, yv)] {
            point.set(key, v).map_err(SweepError::from)?;
        }
        let crate::params::OperatingPoint { params, omega } = point;
        Ok(PointCase {
            params,
            omega,
            value: c as f64,
        })
    }

    /// Expected cost of cell `c` in steps (its run length over its step).
    pub fn expected_cost(&self, base: &Params, c: usize) -> f64 {
        let (ix, iy) = self.cell_xy(c);
        let omega = if self.x.key == OMEGA {
            self.x.values()[ix]
        } else if self.y.key == OMEGA {
            self.y.values()[iy]
        } else {
            self.run.omega
        };
        let tc = crate::params::common_period_s(base.gear.z1, base.gear.z2, omega);
        self.run.t_min.max(self.run.periods * tc) / self.run.integrator.dt.max(1e-12)
    }

    /// The units of work: single cells, or whole rows (in continuation order) when cells are
    /// continued along x.
    pub fn units(&self) -> Vec<Vec<usize>> {
        let (nx, ny) = (self.x.n, self.y.n);
        match self.continuation {
            Continuation::None => (0..nx * ny).map(|c| vec![c]).collect(),
            Continuation::Up => (0..ny)
                .map(|iy| (0..nx).map(|ix| iy * nx + ix).collect())
                .collect(),
            Continuation::Down => (0..ny)
                .map(|iy| (0..nx).rev().map(|ix| iy * nx + ix).collect())
                .collect(),
        }
    }
}

/// Refuses a cell whose run would be too large (the sweep's per-point checks).
fn probe_case(run: &SweepSpec, case: &PointCase) -> Result<(), MapError> {
    let spec = SweepSpec {
        param: OMEGA.into(),
        from: case.omega,
        to: case.omega,
        points: 1,
        ..run.clone()
    };
    spec.validate(&case.params)?;
    Ok(())
}

/// Deals `units` to `n` shards by expected cost: longest unit first, each to the shard with
/// the least work so far (ties: the lower index). Deterministic.
pub fn shard_units(spec: &MapSpec, base: &Params, n: usize) -> Vec<Vec<Vec<usize>>> {
    let units = spec.units();
    let cost: Vec<f64> = units
        .iter()
        .map(|u| u.iter().map(|&c| spec.expected_cost(base, c)).sum())
        .collect();
    let mut order: Vec<usize> = (0..units.len()).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then(a.cmp(&b)));
    let mut load = vec![0.0f64; n.max(1)];
    let mut shards: Vec<Vec<Vec<usize>>> = vec![Vec::new(); n.max(1)];
    for u in order {
        let s = (0..load.len())
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .unwrap_or(0);
        load[s] += cost[u];
        shards[s].push(units[u].clone());
    }
    // Each shard runs its units in grid order (rows stay rows; cells by number).
    for s in &mut shards {
        s.sort_by_key(|u| u.iter().copied().min().unwrap_or(0));
    }
    shards
}

/// The run rules of a map's cells: the spec's, with the per-cell RMS and no waterfall spectra.
fn cell_rules(spec: &MapSpec) -> SweepSpec {
    SweepSpec {
        waterfall_signals: Vec::new(),
        rms_signals: RMS_SIGNALS.to_vec(),
        continue_state: spec.continuation != Continuation::None,
        ..spec.run.clone()
    }
}

/// Cells run between two journal writes (independent cells), at most: enough to keep every
/// lane of every queue busy, few enough that a kill loses little.
pub const BATCH_CELLS: usize = 512;

/// One finished cell of a map: its place in the grid, its two values, and what its run found
/// (None where it diverged: no numbers of a run that blew up).
#[derive(Debug, Clone, PartialEq)]
pub struct MapCell {
    /// Cell number iy·nx + ix.
    pub cell: usize,
    pub ix: usize,
    pub iy: usize,
    /// The x and y values of the cell.
    pub x: f64,
    pub y: f64,
    pub result: Option<CellResult>,
}

/// What one cell's run found.
#[derive(Debug, Clone, PartialEq)]
pub struct CellResult {
    pub impact: Impact,
    pub impact_paper: Impact,
    pub motion: MotionClass,
    /// λ1 and its uncertainty [1/s], where measured.
    pub lle_per_s: Option<f64>,
    pub lle_uncertainty_per_s: Option<f64>,
    /// The Poincaré section's motion in words (commas written as semicolons, as in the file).
    pub section_motion: String,
    pub poincare_clusters: usize,
    pub stats: DeltaStats,
    /// RMS about the mean of each of [`RMS_SIGNALS`], in that order; None where not finite.
    pub rms: [Option<f64>; 4],
    /// Amplitudes of δ at f_m and f_r [m]; None where not on a bin of the spectrum.
    pub delta_amplitude_fm_m: Option<f64>,
    pub delta_amplitude_fr_m: Option<f64>,
}

impl MapCell {
    /// The cell `c` of `spec` from its point's result.
    pub fn of(spec: &MapSpec, c: usize, x: f64, y: f64, pt: &SweepPoint) -> MapCell {
        let (ix, iy) = spec.cell_xy(c);
        let finite = |x: f64| x.is_finite().then_some(x);
        let s = &pt.stats;
        // A statistic that is not finite is no result either (the journal refuses it).
        let stats_finite = [
            s.delta_max,
            s.delta_min,
            s.delta_mean,
            s.delta_rms,
            s.separated_fraction,
            s.back_contact_fraction,
        ]
        .iter()
        .all(|x| x.is_finite());
        let result = (pt.diverged.is_none() && stats_finite).then(|| {
            let (lle, lle_u) = match &pt.lyapunov {
                Some(Ok(l)) => (finite(l.exponents_per_s[0]), finite(l.uncertainty_per_s[0])),
                _ => (None, None),
            };
            CellResult {
                impact: pt.impact,
                impact_paper: pt.impact_paper,
                motion: pt.motion_class,
                lle_per_s: lle,
                lle_uncertainty_per_s: lle_u,
                section_motion: pt.motion_description.replace(',', ";"),
                poincare_clusters: pt.clusters,
                stats: pt.stats,
                rms: RMS_SIGNALS.map(|sig| {
                    pt.rms
                        .iter()
                        .find(|(s, _)| *s == sig)
                        .and_then(|(_, v)| finite(*v))
                }),
                delta_amplitude_fm_m: finite(pt.delta_amplitude_fm),
                delta_amplitude_fr_m: finite(pt.delta_amplitude_fr),
            }
        });
        MapCell {
            cell: c,
            ix,
            iy,
            x,
            y,
            result,
        }
    }

    pub fn diverged(&self) -> bool {
        self.result.is_none()
    }

    /// RMS of δ about its mean [m], where the cell has one.
    pub fn rms_delta_m(&self) -> Option<f64> {
        let i = RMS_SIGNALS.iter().position(|s| *s == Signal::Delta)?;
        self.result.as_ref()?.rms[i]
    }
}

/// Runs the `units` of `spec` in batches, handing each batch's finished cells to `done`.
/// `progress` is called once per finished cell (from any thread).
pub fn run_units(
    base: &Params,
    spec: &MapSpec,
    units: &[Vec<usize>],
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
    done: &mut dyn FnMut(&[MapCell]) -> Result<(), MapError>,
) -> Result<(), MapError> {
    use rayon::prelude::*;
    let rules = cell_rules(spec);
    let (xs, ys) = (spec.x.values(), spec.y.values());
    let cell_of = |c: usize, pt: &SweepPoint| {
        let (ix, iy) = spec.cell_xy(c);
        MapCell::of(spec, c, xs[ix], ys[iy], pt)
    };
    let cancelled = || cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
    if spec.continuation == Continuation::None {
        let cells: Vec<usize> = units.iter().flatten().copied().collect();
        for batch in cells.chunks(spec.batch_cells(base)?) {
            if cancelled() {
                return Err(SweepError::Cancelled.into());
            }
            let cases: Vec<PointCase> = batch
                .iter()
                .map(|&c| spec.case(base, c))
                .collect::<Result<_, _>>()?;
            let points = run_independent(&rules, &cases, cancel, progress);
            let cells: Vec<MapCell> = batch
                .iter()
                .zip(points)
                .map(|(&c, pt)| pt.map(|pt| cell_of(c, &pt)))
                .collect::<Result<_, _>>()?;
            done(&cells)?;
        }
    } else {
        // Rows are chains; as many rows at once as there are threads.
        for batch in units.chunks(rayon::current_num_threads().max(1)) {
            if cancelled() {
                return Err(SweepError::Cancelled.into());
            }
            let rows: Vec<Result<Vec<MapCell>, MapError>> = batch
                .par_iter()
                .map(|unit| {
                    let cases: Vec<PointCase> = unit
                        .iter()
                        .map(|&c| spec.case(base, c))
                        .collect::<Result<_, _>>()?;
                    let points = run_chain(&rules, &cases, cancel, progress, &mut |_| {})?;
                    Ok(unit
                        .iter()
                        .zip(&points)
                        .map(|(&c, pt)| cell_of(c, pt))
                        .collect())
                })
                .collect();
            let mut all = Vec::new();
            for r in rows {
                all.extend(r?);
            }
            done(&all)?;
        }
    }
    Ok(())
}

/// The whole map from cells in any order: one a cell, in cell order. Every cell must be there
/// exactly once (a repeated cell must repeat the same result: parts of one run).
pub fn merge_cells(
    spec: &MapSpec,
    cells: impl IntoIterator<Item = MapCell>,
) -> Result<Vec<MapCell>, MapError> {
    let mut by_cell: Vec<Option<MapCell>> = vec![None; spec.cells()];
    for cell in cells {
        let c = cell.cell;
        let (ix, iy) = (cell.ix, cell.iy);
        if c >= by_cell.len() || spec.cell_xy(c) != (ix, iy) {
            return Err(MapError::Parts(format!(
                "a cell that is not a cell of this map: {c} at ({ix}, {iy})"
            )));
        }
        match &by_cell[c] {
            Some(old) if *old != cell => {
                return Err(MapError::Parts(format!(
                    "cell {c} has two different rows (parts of different runs?)"
                )))
            }
            _ => by_cell[c] = Some(cell),
        }
    }
    let missing: Vec<usize> = (0..by_cell.len())
        .filter(|&c| by_cell[c].is_none())
        .collect();
    if !missing.is_empty() {
        return Err(MapError::Parts(format!(
            "{} of {} cells are missing (first: {:?})",
            missing.len(),
            by_cell.len(),
            &missing[..missing.len().min(8)]
        )));
    }
    Ok(by_cell.into_iter().flatten().collect())
}

/// Counts of a map's cells by impact class (none, single, double), and its diverged cells.
pub fn impact_counts(cells: &[MapCell]) -> ([usize; 3], usize) {
    let mut counts = [0usize; 3];
    let mut diverged = 0;
    for c in cells {
        match c.result.as_ref().map(|r| r.impact) {
            None => diverged += 1,
            Some(Impact::None) => counts[0] += 1,
            Some(Impact::Single) => counts[1] += 1,
            Some(Impact::Double) => counts[2] += 1,
        }
    }
    (counts, diverged)
}

/// A whole map computed in memory (figures, the window): every cell in cell order, the same
/// cells as `gearscope map` writes for the spec.
pub fn run_map(
    base: &Params,
    spec: &MapSpec,
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<MapCell>, MapError> {
    spec.validate(base, true)?;
    let mut cells = Vec::with_capacity(spec.cells());
    run_units(base, spec, &spec.units(), cancel, progress, &mut |batch| {
        cells.extend_from_slice(batch);
        Ok(())
    })?;
    merge_cells(spec, cells)
}
