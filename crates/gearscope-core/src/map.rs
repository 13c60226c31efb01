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
//! - Each cell's row of `map.csv` ([`cell_row`]) is a pure function of the cell: the lockstep
//!   kernel's results do not depend on the other cases of a batch, so a shard, a resumed run
//!   and a single run write the same bytes for a cell. Finished cells are appended to a
//!   journal after every batch ([`Journal`]); a killed run leaves whole rows there (a torn
//!   last line is ignored), and the next run computes only what is missing. [`merge_rows`]
//!   orders the rows by cell, so `map.csv` is byte-identical however it was computed.

use crate::analysis::Impact;
use crate::params::Params;
use crate::sim::Signal;
use crate::sweep::{
    run_chain, run_independent, PointCase, SweepError, SweepPoint, SweepSpec, OMEGA,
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
        if self.key != OMEGA
            && !crate::params::field_spec(&self.key).is_some_and(|f| f.rule.is_numeric())
        {
            return bad(
                "",
                self.key.clone(),
                "`omega` or a numeric parameter key such as mesh.b, mesh.er (see `gearscope params`)",
            );
        }
        if self.n == 0 || self.n > 10_000 {
            return bad("-n", self.n.to_string(), "1 to 10000 values");
        }
        if !(self.from.is_finite() && self.to.is_finite()) {
            return bad(
                "-from/-to",
                format!("{} .. {}", self.from, self.to),
                "finite values",
            );
        }
        if self.from > self.to || (self.n > 1 && self.from == self.to) {
            return bad(
                "-from/-to",
                format!("{} .. {}", self.from, self.to),
                "from < to (an empty or inverted range is refused; one value: n = 1)",
            );
        }
        if self.log && !(self.from > 0.0) {
            return bad(
                "-from",
                self.from.to_string(),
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
        let mut params = base.clone();
        let mut omega = self.run.omega;
        for (key, v) in [(&self.x.key, xv), (&self.y.key, yv)] {
            if key == OMEGA {
                if !(v.is_finite() && v > 0.0) {
                    return Err(MapError::OutOfRange {
                        name: "omega".into(),
                        value: v.to_string(),
                        allowed: "a speed > 0 rad/s".into(),
                    });
                }
                omega = v;
            } else {
                params.set_f64(key, v).map_err(SweepError::from)?;
            }
        }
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
        let tc = 2.0 * std::f64::consts::PI / omega
            * (base.gear.z2 / crate::analysis::gcd(base.gear.z1, base.gear.z2)) as f64;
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

    /// The header of `map.csv`.
    pub fn header(&self) -> String {
        let rms: Vec<String> = RMS_SIGNALS
            .iter()
            .map(|s| format!("rms_{}", s.name()))
            .collect();
        format!(
            "cell,ix,iy,{},{},impact,impact_paper,motion,period,lle,lle_uncertainty,section_motion,poincare_clusters,delta_max,delta_min,delta_mean,delta_rms,separated_fraction,back_contact_fraction,{},delta_amplitude_fm,delta_amplitude_fr,diverged",
            self.x.key,
            self.y.key,
            rms.join(",")
        )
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

/// Runs the `units` of `spec` in batches, handing each batch's finished cells to `done` as
/// (cell, row of `map.csv`). `progress` is called once per finished cell (from any thread).
pub fn run_units(
    base: &Params,
    spec: &MapSpec,
    units: &[Vec<usize>],
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
    done: &mut dyn FnMut(&[(usize, String)]) -> Result<(), MapError>,
) -> Result<(), MapError> {
    use rayon::prelude::*;
    let rules = cell_rules(spec);
    let (xs, ys) = (spec.x.values(), spec.y.values());
    let row_of = |c: usize, pt: &SweepPoint| {
        let (ix, iy) = spec.cell_xy(c);
        cell_row(c, ix, iy, xs[ix], ys[iy], pt)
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
            let rows: Vec<(usize, String)> = batch
                .iter()
                .zip(points)
                .map(|(&c, pt)| pt.map(|pt| (c, row_of(c, &pt))))
                .collect::<Result<_, _>>()?;
            done(&rows)?;
        }
    } else {
        // Rows are chains; as many rows at once as there are threads.
        for batch in units.chunks(rayon::current_num_threads().max(1)) {
            if cancelled() {
                return Err(SweepError::Cancelled.into());
            }
            let rows: Vec<Result<Vec<(usize, String)>, MapError>> = batch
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
                        .map(|(&c, pt)| (c, row_of(c, pt)))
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

/// One cell's row of `map.csv` (no newline). A diverged cell has its coordinates, `diverged =
/// true` and empty results, never numbers of a run that blew up.
pub fn cell_row(c: usize, ix: usize, iy: usize, x: f64, y: f64, pt: &SweepPoint) -> String {
    use crate::output::num;
    let head = format!("{c},{ix},{iy},{},{}", num(x), num(y));
    if pt.diverged.is_some() {
        // impact .. delta_amplitude_fr are empty: 20 fields (RMS_SIGNALS has 4).
        return format!("{head}{}true", ",".repeat(21));
    }
    let (lle, lle_u) = match &pt.lyapunov {
        Some(Ok(l)) => (num(l.exponents_per_s[0]), num(l.uncertainty_per_s[0])),
        _ => (String::new(), String::new()),
    };
    let s = &pt.stats;
    let rms: Vec<String> = RMS_SIGNALS
        .iter()
        .map(|sig| {
            pt.rms
                .iter()
                .find(|(s, _)| s == sig)
                .map_or(String::new(), |(_, v)| finite(*v))
        })
        .collect();
    format!(
        "{head},{},{},{},{},{lle},{lle_u},{},{},{},{},{},{},{},{},{},{},{},false",
        pt.impact.as_str(),
        pt.impact_paper.as_str(),
        pt.motion_class.name(),
        pt.motion_class
            .period()
            .map_or(String::new(), |p| p.to_string()),
        pt.motion_description.replace(',', ";"),
        pt.clusters,
        num(s.delta_max),
        num(s.delta_min),
        num(s.delta_mean),
        num(s.delta_rms),
        num(s.separated_fraction),
        num(s.back_contact_fraction),
        rms.join(","),
        finite(pt.delta_amplitude_fm),
        finite(pt.delta_amplitude_fr),
    )
}

/// A number, or an empty field where there is none.
fn finite(x: f64) -> String {
    if x.is_finite() {
        crate::output::num(x)
    } else {
        String::new()
    }
}

/// The cell number of a journal or `map.csv` row, if the row is whole: it has the header's
/// number of fields.
pub fn row_cell(row: &str, fields: usize) -> Option<usize> {
    if row.split(',').count() != fields {
        return None;
    }
    row.split(',').next()?.parse().ok()
}

/// `map.csv` from rows: the header, then one row a cell in cell order. Every cell must be
/// there exactly once (a repeated cell must repeat the same row).
pub fn merge_rows(
    spec: &MapSpec,
    rows: impl IntoIterator<Item = String>,
) -> Result<String, MapError> {
    let header = spec.header();
    let fields = header.split(',').count();
    let mut by_cell: Vec<Option<String>> = vec![None; spec.cells()];
    for row in rows {
        let Some(c) = row_cell(&row, fields).filter(|&c| c < by_cell.len()) else {
            return Err(MapError::Parts(format!(
                "a row that is not a cell of this map: {}",
                row.chars().take(80).collect::<String>()
            )));
        };
        match &by_cell[c] {
            Some(old) if *old != row => {
                return Err(MapError::Parts(format!(
                    "cell {c} has two different rows (parts of different runs?)"
                )))
            }
            _ => by_cell[c] = Some(row),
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
    let mut out = String::with_capacity(by_cell.len() * 300);
    out.push_str(&header);
    out.push('\n');
    for r in by_cell.into_iter().flatten() {
        out.push_str(&r);
        out.push('\n');
    }
    Ok(out)
}

/// The cells already in a journal's text (its whole rows after the header): (cell, row).
pub fn journal_rows(spec: &MapSpec, text: &str) -> Vec<(usize, String)> {
    let header = spec.header();
    let fields = header.split(',').count();
    let mut lines = text.split_inclusive('\n');
    if lines.next().map(|h| h.trim_end()) != Some(header.as_str()) {
        return Vec::new();
    }
    lines
        // A torn last line (a kill mid-write) has no newline: it does not count.
        .filter(|l| l.ends_with('\n'))
        .map(|l| l.trim_end_matches('\n'))
        .filter_map(|l| row_cell(l, fields).map(|c| (c, l.to_string())))
        // A row of a cell this grid does not have is not this map's.
        .filter(|(c, _)| *c < spec.cells())
        .collect()
}

/// Counts of a finished map by impact class (none, single, double) and diverged cells, from
/// `map.csv`'s text.
pub fn impact_counts(spec: &MapSpec, csv: &str) -> ([usize; 3], usize) {
    let fields = spec.header().split(',').count();
    let mut counts = [0usize; 3];
    let mut diverged = 0;
    for l in csv.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        if f.len() != fields {
            continue;
        }
        if f[fields - 1] == "true" {
            diverged += 1;
            continue;
        }
        match f[5] {
            s if s == Impact::None.as_str() => counts[0] += 1,
            s if s == Impact::Single.as_str() => counts[1] += 1,
            s if s == Impact::Double.as_str() => counts[2] += 1,
            _ => {}
        }
    }
    (counts, diverged)
}

/// A whole map computed in memory (figures, the window): `map.csv`'s text, the same bytes as
/// `gearscope map` writes for the spec.
pub fn run_map(
    base: &Params,
    spec: &MapSpec,
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
) -> Result<String, MapError> {
    spec.validate(base, true)?;
    let mut rows = Vec::with_capacity(spec.cells());
    run_units(base, spec, &spec.units(), cancel, progress, &mut |batch| {
        rows.extend(batch.iter().map(|(_, r)| r.clone()));
        Ok(())
    })?;
    merge_rows(spec, rows)
}
