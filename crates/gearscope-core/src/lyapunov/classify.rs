//! The motion type from λ1, λ2 and the Poincaré section.

pub use crate::analysis::{period_in_common_periods, MotionClass};

/// What the classification rests on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MotionEvidence {
    /// λ1 and its uncertainty [1/s].
    pub lle_per_s: f64,
    pub lle_uncertainty_per_s: f64,
    /// The second exponent and its uncertainty [1/s] (tangent method; None for two
    /// trajectories): a torus attracts, so beside its zero λ1 its λ2 is clearly negative.
    pub second_per_s: Option<f64>,
    pub second_uncertainty_per_s: Option<f64>,
    /// Uncertainty of (λ1 + λ2)/2 (tangent method): the pair's area growth rate, steady
    /// where the separate estimates of a complex Floquet pair oscillate.
    pub pair_uncertainty_per_s: Option<f64>,
    /// The smallest rate the measurement resolves, 1/T [1/s].
    pub resolution_per_s: f64,
    /// Period of the Poincaré section in driving-gear revolutions (None: it does not close
    /// within the detector's longest period), and its distinct clusters.
    pub section_period_revs: Option<u32>,
    pub poincare_clusters: usize,
    /// Revolutions per common period.
    pub revs_per_common_period: u32,
    /// Share of the δ spectrum's power (mean excluded) away from the harmonics of 1/Tc: near 0
    /// for a period-1 line spectrum, large for a broadband one (reported, not decided on).
    pub broadband_fraction: f64,
}

/// How many uncertainties λ1 must lie from zero to count as positive or negative.
pub const SIGNIFICANCE: f64 = 3.0;

/// Whether a measurement of `measured_s` resolves an exponent: it must last one common period
/// Tc. The tangent vectors' stretching varies within each Tc (impacts, the mesh and shaft
/// forcing), so a shorter average is not the orbit's. A shorter one decides no motion.
pub fn resolves(measured_s: f64, common_period_s: f64) -> bool {
    // A window of whole Tc is a sum of steps: its last bits are rounding.
    measured_s >= common_period_s * (1.0 - 1e-6)
}

/// The least uncertainty [1/s] of an exponent measured over `measured_s` too short to resolve
/// it ([`resolves`]): 1/T of resolution, plus 1/T for the alignment transient. The aligned
/// vectors' norm starts a measurement off its mean growth by about one e-fold, which moves
/// the estimate by that over T (measured at 1000 rad/s for T from 1 µs to 10 ms: up to 1.3/T).
pub fn short_measurement_floor(measured_s: f64) -> f64 {
    2.0 / measured_s
}

/// Classifies from λ1 first, the Poincaré section second:
/// - λ1 > 3σ: chaotic (σ: the larger of λ1's uncertainty and the resolution 1/T);
/// - λ1 < −3σ: periodic, period n = lcm(section period, revolutions per Tc) / (revolutions
///   per Tc) common periods — or undetermined when the section has not closed yet (the run
///   is still converging onto the orbit). The least-damped perturbation of a periodic orbit
///   is usually an oscillation: λ1 = λ2 form a complex Floquet pair whose separate estimates
///   oscillate with the pair's rotation, so σ is wide. When λ1 and λ2 are not told apart
///   (λ1 − λ2 ≤ 3(σ + σ2)), the pair's mean (λ1 + λ2)/2 < −3σ_pair with λ1 < 0 counts as
///   negative too (σ_pair: its own uncertainty, at least 1/T);
/// - |λ1| ≤ 3σ: quasi-periodic when the section does not close, λ2 < −3σ2 and λ1 − λ2 > 3(σ + σ2)
///   (an attracting torus: one zero exponent told apart from the negative ones), else
///   undetermined (a periodic orbit at a
///   bifurcation, where λ1 passes through zero, or a run too short to converge — then λ2 is
///   not clearly negative either).
pub fn classify(e: &MotionEvidence) -> MotionClass {
    let sigma = e.lle_uncertainty_per_s.max(e.resolution_per_s);
    let r = e.revs_per_common_period.max(1);
    if !(e.lle_per_s.is_finite() && sigma.is_finite()) {
        return MotionClass::Undetermined;
    }
    if e.lle_per_s > SIGNIFICANCE * sigma {
        return MotionClass::Chaotic;
    }
    let periodic_section = e
        .section_period_revs
        .map(|p| period_in_common_periods(p, r));
    let negative_pair = match (
        e.second_per_s,
        e.second_uncertainty_per_s,
        e.pair_uncertainty_per_s,
    ) {
        (Some(l2), Some(u2), Some(up)) => {
            let s2 = u2.max(e.resolution_per_s);
            let sp = up.max(e.resolution_per_s);
            e.lle_per_s < 0.0
                && e.lle_per_s - l2 <= SIGNIFICANCE * (sigma + s2)
                && 0.5 * (e.lle_per_s + l2) < -SIGNIFICANCE * sp
        }
        _ => false,
    };
    if e.lle_per_s < -SIGNIFICANCE * sigma || negative_pair {
        return periodic_section.map_or(MotionClass::Undetermined, MotionClass::Periodic);
    }
    // A torus: λ1 zero, and the negative λ2 told apart from it (a run still converging onto
    // a periodic orbit has a λ1 that is zero only within an uncertainty as wide as λ2's gap).
    let torus_attracts = match (e.second_per_s, e.second_uncertainty_per_s) {
        (Some(l2), Some(u2)) => {
            let s2 = u2.max(e.resolution_per_s);
            l2 < -SIGNIFICANCE * s2 && e.lle_per_s - l2 > SIGNIFICANCE * (sigma + s2)
        }
        _ => false,
    };
    match periodic_section {
        None if torus_attracts => MotionClass::QuasiPeriodic,
        _ => MotionClass::Undetermined,
    }
}

/// Share of `amplitude`'s power (bin 0 excluded) away from every `harmonic_every`-th bin (the
/// harmonics of 1/Tc when the window holds `harmonic_every` common periods).
pub fn broadband_fraction(amplitude: &[f64], harmonic_every: usize) -> f64 {
    let every = harmonic_every.max(1);
    // Bins beside a harmonic hold its leakage when the window is long enough to tell them.
    let leak = usize::from(every >= 4);
    let (mut total, mut off) = (0.0, 0.0);
    for (k, a) in amplitude.iter().enumerate().skip(1) {
        let p = a * a;
        total += p;
        let near = k % every;
        if near > leak && near < every - leak {
            off += p;
        }
    }
    if total > 0.0 {
        off / total
    } else {
        0.0
    }
}
