//! The mesh's time-varying parts: the mesh stiffness k_m(ψ) over one mesh cycle and the static
//! transmission error e(ψ) as a Fourier series over mesh harmonics, ψ = ω_m t + ψ₀ the mesh
//! phase (one cycle per tooth passing).
//!
//! The parameter file's `[mesh_stiffness]` and `[transmission_error]` tables parse into
//! [`MeshStiffnessSpec`] and [`TransmissionErrorSpec`] (owned, serde). What the equations and
//! the kernel evaluate is their `Copy` runtime form, [`StiffnessShape`] and [`ErrorHarmonics`]:
//! coefficient lists and tables are interned for the life of the process (one copy of each
//! distinct list, see [`intern_pairs`] and [`intern_table`]), so a model, a forcing and a
//! kernel lane stay plain `Copy` data that the hot loop reads without reference counting.
//!
//! The shape is relative: k_m(ψ) = k̄ · s(ψ) with mean(s) = 1 and k̄ = `mesh.km`. The methods
//! (rectangular closed forms, the table's monotone periodic cubic, Fourier extremes) are stated
//! in `shape.rs` and `table.rs`.
//!
//! This module uses no other module of the crate.

mod shape;
mod table;
pub use shape::{Extremes, RectangularZone};
pub use table::PeriodicTable;

use serde::{Deserialize, Serialize};
use std::sync::{Mutex, PoisonError};

/// Most harmonics a Fourier stiffness or transmission error may have.
pub const MAX_HARMONICS: usize = 64;
/// Fewest points of a stiffness table.
pub const MIN_TABLE_POINTS: usize = 8;
/// Most points of a stiffness table.
pub const MAX_TABLE_POINTS: usize = 100_000;

/// `[mesh_stiffness] kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StiffnessKind {
    /// k_m = `mesh.km` at all times (the default).
    #[default]
    Constant,
    /// s(ψ) = 1 + Σₙ cosₙ cos nψ + sinₙ sin nψ.
    Fourier,
    /// One / two tooth pairs in contact alternately: contact ratio ε ∈ (1, 2.5], the double-pair
    /// zone (length ε − 1 cycles) centred at `phase` cycles; mean ε·k_single, k_max/k_min = 2.
    /// For 2 ≤ ε ≤ 2.5: two / three pairs, the three-pair zone ε − 2 cycles long, ratio 3/2.
    Rectangular,
    /// A user's table of k over one mesh period, interpolated periodically.
    Table,
}

/// The `[mesh_stiffness]` table as the file gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshStiffnessSpec {
    pub kind: StiffnessKind,
    /// Fourier: cosine and sine amplitudes relative to the mean, harmonics 1, 2, …
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
    /// Rectangular: contact ratio ε ∈ (1, 2.5].
    pub contact_ratio: f64,
    /// Rectangular: where the double-pair zone is centred [mesh cycles].
    pub phase: f64,
    /// Table: the CSV file it was read from (as given; informational once loaded).
    pub file: Option<String>,
    /// Table: mesh phase [cycles, 0 ≤ x < 1, increasing] and k [N/m] (as read).
    pub table_phase: Vec<f64>,
    pub table_k: Vec<f64>,
}

impl Default for MeshStiffnessSpec {
    /// A constant stiffness; the rectangular wave's keys at their file defaults (ε = 1.6,
    /// centred at phase 0), so the spec is valid as it is.
    fn default() -> Self {
        MeshStiffnessSpec {
            kind: StiffnessKind::Constant,
            cos: Vec::new(),
            sin: Vec::new(),
            contact_ratio: 1.6,
            phase: 0.0,
            file: None,
            table_phase: Vec::new(),
            table_k: Vec::new(),
        }
    }
}

/// The `[transmission_error]` table: harmonics 2, 3, … of the static transmission error
/// (harmonic 1 is `mesh.er`, `mesh.phie`): e(t) = e₀ + Σₙ aₙ sin(n ψ + φₙ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TransmissionErrorSpec {
    /// Amplitudes a₂, a₃, … [m].
    pub amplitude: Vec<f64>,
    /// Phases φ₂, φ₃, … [rad].
    pub phase: Vec<f64>,
}

/// What is wrong with a mesh stiffness or transmission error. Each message names the key,
/// the value and the valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}` = {value}: {why}")]
pub struct MeshError {
    pub key: String,
    pub value: String,
    pub why: String,
}

/// The relative stiffness s(ψ) = k_m(ψ)/k̄ in the form the equations evaluate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StiffnessShape {
    Constant,
    /// (cosₙ, sinₙ) for n = 1, 2, …
    Fourier(&'static [(f64, f64)]),
    Rectangular {
        contact_ratio: f64,
        /// Centre of the double-pair zone [cycles, in [0, 1)].
        centre: f64,
    },
    Table(&'static PeriodicTable),
}

/// Harmonics n = 2, 3, … of the transmission error, entry j for n = j + 2, each stored as
/// (aₙ cos φₙ, aₙ sin φₙ) [m] so that aₙ sin(nψ + φₙ) = aₙ cos φₙ · sin nψ + aₙ sin φₙ · cos nψ
/// is two multiply-adds ([`ErrorHarmonics::amplitudes_and_phases`] gives (aₙ, φₙ) back).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorHarmonics(pub &'static [(f64, f64)]);

impl ErrorHarmonics {
    /// No harmonic beyond the first.
    pub const NONE: ErrorHarmonics = ErrorHarmonics(&[]);

    /// The runtime form of `[transmission_error]`, checked: one finite phase [rad] per finite
    /// amplitude ≥ 0 [m], at most `MAX_HARMONICS − 1` of them (n = 2..=MAX_HARMONICS).
    /// Trailing zero amplitudes are dropped.
    pub fn of(spec: &TransmissionErrorSpec) -> Result<ErrorHarmonics, MeshError> {
        let (amplitude, phase) = (&spec.amplitude, &spec.phase);
        let error = |key: &str, value: String, why: String| MeshError {
            key: key.into(),
            value,
            why,
        };
        if amplitude.len() != phase.len() {
            return Err(error(
                "transmission_error.phase",
                format!("{} entries", phase.len()),
                format!(
                    "one phase per amplitude: `transmission_error.amplitude` has {} entries",
                    amplitude.len()
                ),
            ));
        }
        if amplitude.len() > MAX_HARMONICS - 1 {
            return Err(error(
                "transmission_error.amplitude",
                format!("{} entries", amplitude.len()),
                format!(
                    "at most {} harmonics (n = 2..={MAX_HARMONICS}; n = 1 is `mesh.er`)",
                    MAX_HARMONICS - 1
                ),
            ));
        }
        if let Some(i) = amplitude.iter().position(|a| !(a.is_finite() && *a >= 0.0)) {
            return Err(error(
                "transmission_error.amplitude",
                amplitude[i].to_string(),
                format!(
                    "the amplitude of harmonic {} must be finite and ≥ 0 m (a phase of π \
                     reverses its sign)",
                    i + 2
                ),
            ));
        }
        if let Some(i) = phase.iter().position(|p| !p.is_finite()) {
            return Err(error(
                "transmission_error.phase",
                phase[i].to_string(),
                format!(
                    "the phase of harmonic {} must be a finite number of radians",
                    i + 2
                ),
            ));
        }
        let mut terms: Vec<(f64, f64)> = amplitude
            .iter()
            .zip(phase)
            .map(|(&a, &p)| {
                let (sin_p, cos_p) = p.sin_cos();
                (a * cos_p, a * sin_p)
            })
            .collect();
        while terms.last().is_some_and(|&(c, s)| c == 0.0 && s == 0.0) {
            terms.pop();
        }
        if terms.is_empty() {
            return Ok(ErrorHarmonics::NONE);
        }
        Ok(ErrorHarmonics(intern_pairs(terms)))
    }

    /// No harmonic beyond the first.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// (aₙ [m], φₙ [rad]) for n = 2, 3, … (φₙ = 0 where aₙ = 0).
    pub fn amplitudes_and_phases(&self) -> Vec<(f64, f64)> {
        self.0
            .iter()
            .map(|&(c, s)| (c.hypot(s), s.atan2(c)))
            .collect()
    }

    /// Σₙ≥₂ aₙ sin(nψ + φₙ) [m] and its derivative with respect to ψ [m/rad], from sin ψ and
    /// cos ψ: sin nψ, cos nψ by angle addition, no trigonometric call.
    #[inline]
    pub fn value_and_slope(&self, sin_psi: f64, cos_psi: f64) -> (f64, f64) {
        let (mut sin_n, mut cos_n) = (
            2.0 * sin_psi * cos_psi,
            cos_psi * cos_psi - sin_psi * sin_psi,
        );
        let (mut value, mut slope, mut n) = (0.0, 0.0, 2.0);
        for &(a_cos, a_sin) in self.0 {
            value += a_cos * sin_n + a_sin * cos_n;
            slope += n * (a_cos * cos_n - a_sin * sin_n);
            (sin_n, cos_n) = (
                sin_n * cos_psi + cos_n * sin_psi,
                cos_n * cos_psi - sin_n * sin_psi,
            );
            n += 1.0;
        }
        (value, slope)
    }
}

/// Interned coefficient lists (Fourier stiffness, transmission-error harmonics).
static PAIRS: Mutex<Vec<&'static [(f64, f64)]>> = Mutex::new(Vec::new());
/// Interned stiffness tables.
static TABLES: Mutex<Vec<&'static PeriodicTable>> = Mutex::new(Vec::new());

/// The registry's copy of `value`: the one already there if equal (`same`), else `value`
/// leaked and recorded. A poisoned lock is recovered: the registry is only ever appended to.
fn intern<T: ?Sized + Sync + 'static>(
    registry: &Mutex<Vec<&'static T>>,
    value: Box<T>,
    same: impl Fn(&T, &T) -> bool,
) -> &'static T {
    let mut known = registry.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(&found) = known.iter().find(|&&k| same(k, &*value)) {
        return found;
    }
    let leaked: &'static T = Box::leak(value);
    known.push(leaked);
    leaked
}

/// One process-wide copy of a coefficient list: equal lists (every f64 equal by `to_bits`, so
/// 0.0 and −0.0 differ) give the same reference. Each distinct list is leaked once: memory is
/// bounded by the number of distinct lists a process sees.
pub fn intern_pairs(v: Vec<(f64, f64)>) -> &'static [(f64, f64)] {
    intern(&PAIRS, v.into_boxed_slice(), |a, b| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| x.0.to_bits() == y.0.to_bits() && x.1.to_bits() == y.1.to_bits())
    })
}

/// One process-wide copy of a table (equal to the last bit gives the same reference); each
/// distinct table is leaked once: memory is bounded by the number of distinct tables a process
/// sees.
pub fn intern_table(t: PeriodicTable) -> &'static PeriodicTable {
    intern(&TABLES, Box::new(t), PeriodicTable::same_bits)
}

/// What `gearscope stiffness` prints: k_m's mean, extremes and harmonics relative to the mean.
#[derive(Debug, Clone, Serialize)]
pub struct StiffnessReport {
    /// k̄ [N/m].
    pub mean_n_per_m: f64,
    /// Smallest k_m [N/m] and where [mesh cycles].
    pub min_n_per_m: f64,
    pub min_at_cycles: f64,
    /// Largest k_m [N/m] and where [mesh cycles].
    pub max_n_per_m: f64,
    pub max_at_cycles: f64,
    /// αₙ, βₙ (n = 1, 2, …): k_m/k̄ = 1 + Σ αₙ cos nψ + βₙ sin nψ.
    pub alpha: Vec<f64>,
    pub beta: Vec<f64>,
    /// Where the shape comes from (e.g. "rectangular, contact_ratio = 1.6", a file name).
    pub source: String,
}

/// The report of `shape` about the mean `mean_n_per_m` [N/m], with its first `harmonics`.
pub fn report(
    shape: &StiffnessShape,
    mean_n_per_m: f64,
    harmonics: usize,
    source: String,
) -> StiffnessReport {
    let extremes = shape.extremes();
    let (alpha, beta): (Vec<f64>, Vec<f64>) = shape.harmonics(harmonics).into_iter().unzip();
    StiffnessReport {
        mean_n_per_m,
        min_n_per_m: mean_n_per_m * extremes.min,
        min_at_cycles: extremes.min_at_cycles,
        max_n_per_m: mean_n_per_m * extremes.max,
        max_at_cycles: extremes.max_at_cycles,
        alpha,
        beta,
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn error_spec(amplitude: &[f64], phase: &[f64]) -> TransmissionErrorSpec {
        TransmissionErrorSpec {
            amplitude: amplitude.to_vec(),
            phase: phase.to_vec(),
        }
    }

    #[test]
    fn interning_returns_one_reference_per_distinct_list() {
        let a = intern_pairs(vec![(0.125, -3.5), (1e-3, 7.0)]);
        let b = intern_pairs(vec![(0.125, -3.5), (1e-3, 7.0)]);
        let c = intern_pairs(vec![(0.125, -3.5), (1e-3, 7.5)]);
        let d = intern_pairs(vec![(-0.0, -3.5), (1e-3, 7.0)]);
        assert!(std::ptr::eq(a, b));
        assert!(!std::ptr::eq(a, c) && !std::ptr::eq(a, d));
        assert_eq!(a, &[(0.125, -3.5), (1e-3, 7.0)]);
        let phases: Vec<f64> = (0..8).map(|i| i as f64 / 8.0).collect();
        let k: Vec<f64> = (0..8).map(|i| 1e8 + i as f64 * 1e6).collect();
        let t1 = intern_table(PeriodicTable::new(&phases, &k).unwrap());
        let t2 = intern_table(PeriodicTable::new(&phases, &k).unwrap());
        let t3 = intern_table(PeriodicTable::new(&phases, &[2e8; 8]).unwrap());
        assert!(std::ptr::eq(t1, t2) && !std::ptr::eq(t1, t3));
    }

    #[test]
    fn error_harmonics_recurrence_matches_direct_sines() {
        let (amplitude, phase) = ([2e-6, 0.0, 5e-7, 1e-7], [0.3, 1.0, -2.0, PI]);
        let harmonics = ErrorHarmonics::of(&error_spec(&amplitude, &phase)).unwrap();
        assert!(!harmonics.is_empty());
        for j in 0..500 {
            let psi = -7.0 + j as f64 * 0.031;
            let direct: f64 = (0..4)
                .map(|i| amplitude[i] * ((i + 2) as f64 * psi + phase[i]).sin())
                .sum();
            let direct_slope: f64 = (0..4)
                .map(|i| (i + 2) as f64 * amplitude[i] * ((i + 2) as f64 * psi + phase[i]).cos())
                .sum();
            let (value, slope) = harmonics.value_and_slope(psi.sin(), psi.cos());
            assert!(
                (value - direct).abs() < 1e-19,
                "ψ = {psi}: {value} vs {direct}"
            );
            assert!((slope - direct_slope).abs() < 1e-18, "ψ = {psi}");
            let h = 1e-5;
            let central = (harmonics
                .value_and_slope((psi + h).sin(), (psi + h).cos())
                .0
                - harmonics
                    .value_and_slope((psi - h).sin(), (psi - h).cos())
                    .0)
                / (2.0 * h);
            assert!(
                (slope - central).abs() < 1e-13,
                "ψ = {psi}: {slope} vs {central}"
            );
        }
        let back = harmonics.amplitudes_and_phases();
        assert!((back[0].0 - 2e-6).abs() < 1e-21 && (back[0].1 - 0.3).abs() < 1e-14);
        assert!((back[2].1 + 2.0).abs() < 1e-14);
    }

    #[test]
    fn error_harmonics_bad_inputs_name_their_key() {
        let key = |a: &[f64], p: &[f64]| ErrorHarmonics::of(&error_spec(a, p)).unwrap_err().key;
        assert_eq!(key(&[1e-6, 1e-6], &[0.0]), "transmission_error.phase");
        assert_eq!(key(&[-1e-6], &[0.0]), "transmission_error.amplitude");
        assert_eq!(key(&[f64::NAN], &[0.0]), "transmission_error.amplitude");
        assert_eq!(key(&[1e-6], &[f64::INFINITY]), "transmission_error.phase");
        let many = vec![1e-7; MAX_HARMONICS];
        assert_eq!(key(&many, &many), "transmission_error.amplitude");
        let most = vec![1e-7; MAX_HARMONICS - 1];
        assert!(ErrorHarmonics::of(&error_spec(&most, &most)).is_ok());
        let zeros = ErrorHarmonics::of(&error_spec(&[0.0, 0.0], &[1.0, 2.0])).unwrap();
        assert!(zeros.is_empty() && zeros.value_and_slope(0.6, 0.8) == (0.0, 0.0));
    }

    #[test]
    fn report_scales_the_rectangular_wave_by_the_mean() {
        let spec = MeshStiffnessSpec {
            kind: StiffnessKind::Rectangular,
            contact_ratio: 1.6,
            phase: 0.0,
            ..Default::default()
        };
        let shape = StiffnessShape::of(&spec).unwrap();
        let report = report(&shape, 3.2e8, 3, "rectangular".into());
        // One pair k̄/ε = 2e8 N/m, two pairs 4e8 N/m.
        assert!((report.min_n_per_m - 2e8).abs() < 1e-6 && (report.max_n_per_m - 4e8).abs() < 1e-6);
        // α₁ = 2/(π ε) sin(π (ε − 1)) at centre 0, β₁ = 0.
        let alpha_1 = 2.0 / (PI * 1.6) * (PI * 0.6).sin();
        assert!((report.alpha[0] - alpha_1).abs() < 1e-15 && report.beta[0].abs() < 1e-15);
        assert_eq!((report.alpha.len(), report.beta.len()), (3, 3));
        assert!(report.max_at_cycles == 0.0 && report.min_at_cycles == 0.5);
    }
}
