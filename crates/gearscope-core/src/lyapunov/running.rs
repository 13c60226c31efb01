//! A measurement in increments without an end (the window's live λ1).

use super::*;

/// The exponents so far of a [`RunningLyapunov`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunningEstimate {
    /// Exponents (largest first) and their uncertainties (the two halves, as [`spectrum`]).
    pub exponents: Vec<f64>,
    pub uncertainty: Vec<f64>,
    /// Uncertainty of (λ1 + λ2)/2, as [`LyapunovSpectrum::pair_uncertainty`].
    pub pair_uncertainty: Option<f64>,
    /// Time measured so far (after the settling time).
    pub measured_time: f64,
    /// λ1 as it converged: (time into the measurement, estimate).
    pub running_largest: Vec<(f64, f64)>,
}

/// The measurement of [`spectrum`] in increments without an end (the window's live λ1): the
/// tangent vectors follow the system from the start; the logs count after `settle` (time of
/// the system) only.
pub struct RunningLyapunov<S: TangentSystem> {
    sys: S,
    tangents: Vec<Vec<f64>>,
    every: u64,
    steps: u64,
    settle: f64,
    start: Option<f64>,
    logs: Vec<f64>,
    /// (time into the measurement, cumulative logs) at every re-orthonormalisation, thinned
    /// to at most [`RunningLyapunov::HISTORY`] entries.
    history: Vec<(f64, Vec<f64>)>,
}

impl<S: TangentSystem> RunningLyapunov<S> {
    const HISTORY: usize = 512;

    pub fn new(sys: S, count: usize, reorthonormalise_every: u64, settle: f64) -> Self {
        let n = sys.dim();
        let k = count.clamp(1, n);
        RunningLyapunov {
            tangents: (0..k)
                .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
                .collect(),
            sys,
            every: reorthonormalise_every.max(1),
            steps: 0,
            settle,
            start: None,
            logs: vec![0.0; k],
            history: Vec::new(),
        }
    }

    /// Takes `steps` steps of the system and its tangent vectors.
    pub fn advance(&mut self, steps: u64) -> Result<(), LyapunovError> {
        for _ in 0..steps {
            self.sys.step(&mut self.tangents)?;
            self.steps += 1;
            if !self.steps.is_multiple_of(self.every) {
                continue;
            }
            let r = orthonormalise(&mut self.tangents);
            let t = self.sys.time();
            match self.start {
                None if t >= self.settle => {
                    self.start = Some(t);
                    self.history.push((0.0, self.logs.clone()));
                }
                None => {}
                Some(t0) => {
                    for (acc, r) in self.logs.iter_mut().zip(r) {
                        *acc += r.max(f64::MIN_POSITIVE).ln();
                    }
                    self.history.push((t - t0, self.logs.clone()));
                    if self.history.len() > 2 * Self::HISTORY {
                        // Thin evenly in time: one entry per 1/HISTORY of the span (the
                        // first and the last stay), so the early convergence stays drawn.
                        let span = t - t0;
                        let mut kept: Vec<(f64, Vec<f64>)> = Vec::with_capacity(Self::HISTORY + 2);
                        let mut next = 0.0;
                        let last = self.history.len() - 1;
                        for (i, e) in self.history.drain(..).enumerate() {
                            if e.0 >= next || i == last {
                                next = e.0 + span / Self::HISTORY as f64;
                                kept.push(e);
                            }
                        }
                        self.history = kept;
                    }
                }
            }
        }
        Ok(())
    }

    /// The estimate so far; None until the measurement has begun and run a little.
    pub fn estimate(&self) -> Option<RunningEstimate> {
        let &(total, ref logs) = self.history.last()?;
        if total <= 0.0 || self.history.len() < 4 {
            return None;
        }
        // The entry nearest half-way splits the measurement into its two halves.
        let (th, ref lh) = *self.history.iter().min_by(|a, b| {
            (a.0 - 0.5 * total)
                .abs()
                .total_cmp(&(b.0 - 0.5 * total).abs())
        })?;
        let mut pairs: Vec<(f64, f64)> = (0..logs.len())
            .map(|i| {
                let lambda = logs[i] / total;
                let (a, b) = (
                    lh[i] / th.max(f64::MIN_POSITIVE),
                    (logs[i] - lh[i]) / (total - th).max(f64::MIN_POSITIVE),
                );
                (lambda, 0.5 * (a - b).abs())
            })
            .collect();
        // The first two vectors' logs over each half.
        let two = logs.len() >= 2;
        let first = two.then(|| [lh[0], lh[1]]);
        let second = two.then(|| [logs[0] - lh[0], logs[1] - lh[1]]);
        let pair_uncertainty = super::pair_uncertainty(
            first.as_ref().map(|x| &x[..]),
            second.as_ref().map(|x| &x[..]),
            th.max(f64::MIN_POSITIVE),
            (total - th).max(f64::MIN_POSITIVE),
        );
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        Some(RunningEstimate {
            pair_uncertainty,
            exponents: pairs.iter().map(|p| p.0).collect(),
            uncertainty: pairs.iter().map(|p| p.1).collect(),
            measured_time: total,
            running_largest: self
                .history
                .iter()
                .skip(1)
                .map(|(t, l)| (*t, l.iter().cloned().fold(f64::NEG_INFINITY, f64::max) / t))
                .collect(),
        })
    }
}
