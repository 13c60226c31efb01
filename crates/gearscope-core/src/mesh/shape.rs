//! The relative mesh stiffness s(ψ) = k_m(ψ)/k̄ of [`StiffnessShape`]: built and checked from
//! the file's `[mesh_stiffness]`, evaluated in the hot loop, its extremes and harmonics.
//!
//! - Rectangular, contact ratio ε, n = ⌊ε⌋: n + 1 pairs in contact over a zone of ε − n cycles
//!   centred at `centre`, n pairs elsewhere, each pair of stiffness k̄/ε, so mean(s) = 1 and
//!   s = (n + 1)/ε in the zone, n/ε outside: k_max/k_min = 2 for 1 < ε < 2, (n + 1)/n = 3/2 for
//!   2 < ε ≤ 2.5, and s ≡ 1 at ε = 2. Its harmonics are closed-form: a zone of relative height
//!   h, width w cycles, centred at c has αₖ + iβₖ = (2h/(πk)) sin(πkw) e^{2πikc}.
//! - Fourier: extremes by sampling 64 points per harmonic (plus 64) and refining the best sample
//!   by golden-section search over its two neighbouring intervals.
//! - Table: see [`PeriodicTable`].

use super::{
    intern_pairs, intern_table, MeshError, MeshStiffnessSpec, PeriodicTable, StiffnessKind,
    StiffnessShape, MAX_HARMONICS,
};
use std::f64::consts::{PI, TAU};

/// The smallest and largest relative stiffness s = k_m/k̄ over the mesh period and where
/// [mesh cycles, in [0, 1)].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    pub min: f64,
    pub min_at_cycles: f64,
    pub max: f64,
    pub max_at_cycles: f64,
}

fn mesh_error(key: &str, value: impl ToString, why: impl Into<String>) -> MeshError {
    MeshError {
        key: key.into(),
        value: value.to_string(),
        why: why.into(),
    }
}

/// A number for a message: three decimals, or three significant digits when smaller.
fn short(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

/// 1 + Σₙ aₙ cos nψ + bₙ sin nψ, with cos nψ, sin nψ by angle addition from cos ψ, sin ψ.
#[inline]
fn fourier(coefficients: &[(f64, f64)], sin_psi: f64, cos_psi: f64) -> f64 {
    let (mut sin_n, mut cos_n) = (sin_psi, cos_psi);
    let mut sum = 1.0;
    for &(a, b) in coefficients {
        sum += a * cos_n + b * sin_n;
        (sin_n, cos_n) = (
            sin_n * cos_psi + cos_n * sin_psi,
            cos_n * cos_psi - sin_n * sin_psi,
        );
    }
    sum
}

/// ⌊ε⌋ for ε ∈ (1, 2.5] (the range `StiffnessShape::of` checks), without a call to floor.
#[inline]
fn pairs_outside_zone(contact_ratio: f64) -> f64 {
    if contact_ratio >= 2.0 {
        2.0
    } else {
        1.0
    }
}

/// The rectangular wave at phase `s` [cycles]: (pairs in contact)/ε.
#[inline]
fn rectangular(contact_ratio: f64, centre: f64, s: f64) -> f64 {
    let z = RectangularZone::of(contact_ratio, centre);
    let shifted = s - centre + z.half_zone;
    // In [0, 1] (1 only by rounding, just before the zone: outside it, as it should be).
    let from_zone_start = shifted - shifted.floor();
    if from_zone_start < z.zone {
        z.high
    } else {
        z.low
    }
}

/// The rectangular wave's constants, as the wave and the lockstep kernel both evaluate it:
/// s(ψ) = `high` where (s − centre + half_zone) mod 1 < `zone`, else `low`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectangularZone {
    pub centre: f64,
    /// Length of the zone with one pair more [cycles], and half of it.
    pub zone: f64,
    pub half_zone: f64,
    /// Relative stiffness outside and inside the zone: pairs/ε and (pairs + 1)/ε.
    pub low: f64,
    pub high: f64,
}

impl RectangularZone {
    pub fn of(contact_ratio: f64, centre: f64) -> RectangularZone {
        let pairs = pairs_outside_zone(contact_ratio);
        let zone = contact_ratio - pairs;
        RectangularZone {
            centre,
            zone,
            half_zone: 0.5 * zone,
            low: pairs / contact_ratio,
            high: (pairs + 1.0) / contact_ratio,
        }
    }
}

/// A phase in [0, 1) cycles (rem_euclid of a tiny negative number rounds up to 1).
fn wrap_cycles(s: f64) -> f64 {
    let wrapped = s.rem_euclid(1.0);
    if wrapped < 1.0 {
        wrapped
    } else {
        0.0
    }
}

/// The minimum of `f` near the bracket [a, b] by golden-section search: (x, f(x)).
fn golden_minimum(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut x1, mut x2) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    // The bracket shrinks by 0.618 per step: 100 steps reach the spacing of f64 near 1.
    for _ in 0..100 {
        if b - a <= 1e-15 {
            break;
        }
        if f1 < f2 {
            (b, x2, f2) = (x2, x1, f1);
            x1 = b - ratio * (b - a);
            f1 = f(x1);
        } else {
            (a, x1, f1) = (x1, x2, f2);
            x2 = a + ratio * (b - a);
            f2 = f(x2);
        }
    }
    if f1 < f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

fn fourier_extremes(coefficients: &[(f64, f64)]) -> Extremes {
    let at = |x: f64| {
        let (sin_psi, cos_psi) = (TAU * x).sin_cos();
        fourier(coefficients, sin_psi, cos_psi)
    };
    let samples = 64 * (coefficients.len() + 1);
    let step = 1.0 / samples as f64;
    let (mut lo, mut hi) = ((0.0, at(0.0)), (0.0, at(0.0)));
    for j in 1..samples {
        let x = j as f64 * step;
        let v = at(x);
        if v < lo.1 {
            lo = (x, v);
        }
        if v > hi.1 {
            hi = (x, v);
        }
    }
    let refined_lo = golden_minimum(at, lo.0 - step, lo.0 + step);
    let refined_hi = golden_minimum(|x| -at(x), hi.0 - step, hi.0 + step);
    // Keep the sample where the search did not improve on it.
    let (min_at, min) = if refined_lo.1 < lo.1 { refined_lo } else { lo };
    let (max_at, max) = if -refined_hi.1 > hi.1 {
        (refined_hi.0, -refined_hi.1)
    } else {
        hi
    };
    Extremes {
        min,
        min_at_cycles: wrap_cycles(min_at),
        max,
        max_at_cycles: wrap_cycles(max_at),
    }
}

/// The error for a shape that is ≤ 0 somewhere (or not a number).
fn not_positive(key: &str, value: String, extremes: &Extremes) -> MeshError {
    mesh_error(
        key,
        value,
        format!(
            "k_m/k̄ = {} at phase {} cycles: the stiffness must be > 0 over the whole mesh period",
            short(extremes.min),
            short(extremes.min_at_cycles)
        ),
    )
}

fn fourier_of(cos: &[f64], sin: &[f64]) -> Result<StiffnessShape, MeshError> {
    for (key, list) in [("mesh_stiffness.cos", cos), ("mesh_stiffness.sin", sin)] {
        if list.len() > MAX_HARMONICS {
            return Err(mesh_error(
                key,
                format!("{} harmonics", list.len()),
                format!("at most {MAX_HARMONICS} harmonics"),
            ));
        }
        if let Some(i) = list.iter().position(|a| !a.is_finite()) {
            return Err(mesh_error(
                key,
                list[i],
                format!(
                    "harmonic {} must be a finite amplitude relative to the mean",
                    i + 1
                ),
            ));
        }
    }
    let get = |list: &[f64], i: usize| list.get(i).copied().unwrap_or(0.0);
    let mut pairs: Vec<(f64, f64)> = (0..cos.len().max(sin.len()))
        .map(|i| (get(cos, i), get(sin, i)))
        .collect();
    while pairs.last().is_some_and(|&(a, b)| a == 0.0 && b == 0.0) {
        pairs.pop();
    }
    if pairs.is_empty() {
        return Ok(StiffnessShape::Constant);
    }
    let extremes = fourier_extremes(&pairs);
    if !(extremes.min > 0.0) {
        // Name the list that holds the harmonics, or both where both do.
        let (key, value) = match (cos.is_empty(), sin.is_empty()) {
            (false, true) => ("mesh_stiffness.cos", format!("{cos:?}")),
            (true, false) => ("mesh_stiffness.sin", format!("{sin:?}")),
            _ => (
                "mesh_stiffness.cos, mesh_stiffness.sin",
                format!("{cos:?}, {sin:?}"),
            ),
        };
        return Err(not_positive(key, value, &extremes));
    }
    Ok(StiffnessShape::Fourier(intern_pairs(pairs)))
}

impl StiffnessShape {
    /// The runtime shape of a `[mesh_stiffness]` table, checked: contact ratio in (1, 2.5],
    /// finite phase and amplitudes, at most [`MAX_HARMONICS`], a valid table (see
    /// [`PeriodicTable::new`]; `table_phase`/`table_k` must be loaded), and s > 0 over the whole
    /// period. A Fourier series without a nonzero harmonic is [`StiffnessShape::Constant`].
    pub fn of(spec: &MeshStiffnessSpec) -> Result<StiffnessShape, MeshError> {
        match spec.kind {
            StiffnessKind::Constant => Ok(StiffnessShape::Constant),
            StiffnessKind::Fourier => fourier_of(&spec.cos, &spec.sin),
            StiffnessKind::Rectangular => {
                let contact_ratio = spec.contact_ratio;
                if !(contact_ratio > 1.0 && contact_ratio <= 2.5) {
                    return Err(mesh_error(
                        "mesh_stiffness.contact_ratio",
                        contact_ratio,
                        "the contact ratio must lie in the valid range (1, 2.5]",
                    ));
                }
                if !spec.phase.is_finite() {
                    return Err(mesh_error(
                        "mesh_stiffness.phase",
                        spec.phase,
                        "the centre of the double-pair zone must be a finite number of mesh cycles",
                    ));
                }
                let centre = wrap_cycles(spec.phase);
                Ok(StiffnessShape::Rectangular {
                    contact_ratio,
                    centre,
                })
            }
            StiffnessKind::Table => {
                if spec.table_phase.is_empty() && spec.table_k.is_empty() {
                    return Err(mesh_error(
                        "mesh_stiffness.file",
                        spec.file.as_deref().unwrap_or("(none)"),
                        "kind = \"table\" needs a CSV file with columns `phase` (mesh cycles) \
                         and `k` (N/m) over one mesh period",
                    ));
                }
                let table = PeriodicTable::new(&spec.table_phase, &spec.table_k)?;
                let (min, min_at_cycles, max, max_at_cycles) = table.extremes();
                let extremes = Extremes {
                    min,
                    min_at_cycles,
                    max,
                    max_at_cycles,
                };
                if !(min > 0.0) {
                    let value = spec.file.clone().unwrap_or_else(|| "(table)".into());
                    return Err(not_positive("mesh_stiffness.table", value, &extremes));
                }
                Ok(StiffnessShape::Table(intern_table(table)))
            }
        }
    }

    /// Whether s ≡ 1: constant, a Fourier series without harmonics, or a rectangular wave of
    /// whole contact ratio (ε = 2: always two pairs).
    pub fn is_constant(&self) -> bool {
        match *self {
            StiffnessShape::Constant => true,
            StiffnessShape::Fourier(coefficients) => coefficients.is_empty(),
            StiffnessShape::Rectangular { contact_ratio, .. } => {
                contact_ratio == pairs_outside_zone(contact_ratio)
            }
            StiffnessShape::Table(_) => false,
        }
    }

    /// s(ψ) at ψ = 2π·`s_cycles` (any real mesh phase in cycles).
    #[inline]
    pub fn relative(&self, s_cycles: f64) -> f64 {
        match *self {
            StiffnessShape::Constant => 1.0,
            StiffnessShape::Fourier(coefficients) => {
                let (sin_psi, cos_psi) = (TAU * s_cycles.rem_euclid(1.0)).sin_cos();
                fourier(coefficients, sin_psi, cos_psi)
            }
            StiffnessShape::Rectangular {
                contact_ratio,
                centre,
            } => rectangular(contact_ratio, centre, s_cycles),
            StiffnessShape::Table(table) => table.relative(s_cycles),
        }
    }

    /// s(ψ) given the phase both in cycles and as sin ψ, cos ψ (the hot loop's entry: a Fourier
    /// series uses only sin ψ, cos ψ and makes no trigonometric call; the others use
    /// `s_cycles`).
    #[inline]
    pub fn relative_trig(&self, s_cycles: f64, sin_psi: f64, cos_psi: f64) -> f64 {
        match *self {
            StiffnessShape::Constant => 1.0,
            StiffnessShape::Fourier(coefficients) => fourier(coefficients, sin_psi, cos_psi),
            StiffnessShape::Rectangular {
                contact_ratio,
                centre,
            } => rectangular(contact_ratio, centre, s_cycles),
            StiffnessShape::Table(table) => table.relative(s_cycles),
        }
    }

    /// (αₖ, βₖ) for k = 1..=`count`, with s(ψ) = 1 + Σ αₖ cos kψ + βₖ sin kψ.
    pub fn harmonics(&self, count: usize) -> Vec<(f64, f64)> {
        match *self {
            StiffnessShape::Constant => vec![(0.0, 0.0); count],
            StiffnessShape::Fourier(coefficients) => (0..count)
                .map(|i| coefficients.get(i).copied().unwrap_or((0.0, 0.0)))
                .collect(),
            StiffnessShape::Rectangular {
                contact_ratio,
                centre,
            } => {
                let zone = contact_ratio - pairs_outside_zone(contact_ratio);
                (1..=count)
                    .map(|k| {
                        let k = k as f64;
                        let amplitude = 2.0 / (PI * k * contact_ratio) * (PI * k * zone).sin();
                        let (sin_c, cos_c) = (TAU * k * centre).sin_cos();
                        (amplitude * cos_c, amplitude * sin_c)
                    })
                    .collect()
            }
            StiffnessShape::Table(table) => table.harmonics(count),
        }
    }

    /// The smallest and largest s over the period and where.
    pub fn extremes(&self) -> Extremes {
        match *self {
            StiffnessShape::Constant => Extremes {
                min: 1.0,
                min_at_cycles: 0.0,
                max: 1.0,
                max_at_cycles: 0.0,
            },
            StiffnessShape::Fourier(coefficients) => fourier_extremes(coefficients),
            StiffnessShape::Rectangular {
                contact_ratio,
                centre,
            } => {
                let pairs = pairs_outside_zone(contact_ratio);
                let in_zone = if contact_ratio > pairs { 1.0 } else { 0.0 };
                Extremes {
                    min: pairs / contact_ratio,
                    min_at_cycles: (centre + 0.5).rem_euclid(1.0),
                    max: (pairs + in_zone) / contact_ratio,
                    max_at_cycles: centre,
                }
            }
            StiffnessShape::Table(table) => {
                let (min, min_at_cycles, max, max_at_cycles) = table.extremes();
                Extremes {
                    min,
                    min_at_cycles,
                    max,
                    max_at_cycles,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rectangular_spec(contact_ratio: f64, phase: f64) -> MeshStiffnessSpec {
        MeshStiffnessSpec {
            kind: StiffnessKind::Rectangular,
            contact_ratio,
            phase,
            ..Default::default()
        }
    }

    fn fourier_spec(cos: &[f64], sin: &[f64]) -> MeshStiffnessSpec {
        MeshStiffnessSpec {
            kind: StiffnessKind::Fourier,
            cos: cos.to_vec(),
            sin: sin.to_vec(),
            ..Default::default()
        }
    }

    /// Midpoint rule, 200 000 cells: every zone edge of the cases below (multiples of 0.05
    /// cycles) falls on a cell boundary, so the rule sees the exact piecewise-constant wave.
    fn midpoint_mean(f: impl Fn(f64) -> f64) -> f64 {
        let n = 200_000;
        (0..n).map(|j| f((j as f64 + 0.5) / n as f64)).sum::<f64>() / n as f64
    }

    #[test]
    fn rectangular_harmonics_match_a_numerical_fourier_integral() {
        for (contact_ratio, phase) in [
            (1.6, 0.0),
            (1.6, 0.25),
            (1.3, 0.0),
            (1.3, 0.25),
            (2.2, 0.25),
        ] {
            let shape = StiffnessShape::of(&rectangular_spec(contact_ratio, phase)).unwrap();
            let mean = midpoint_mean(|x| shape.relative(x));
            assert!(
                (mean - 1.0).abs() < 1e-10,
                "ε = {contact_ratio}: mean {mean}"
            );
            for (j, (alpha, beta)) in shape.harmonics(8).into_iter().enumerate() {
                let w = TAU * (j + 1) as f64;
                let a = 2.0 * midpoint_mean(|x| shape.relative(x) * (w * x).cos());
                let b = 2.0 * midpoint_mean(|x| shape.relative(x) * (w * x).sin());
                assert!(
                    (alpha - a).abs() < 1e-9 && (beta - b).abs() < 1e-9,
                    "ε = {contact_ratio}, phase {phase}, k = {}: ({alpha}, {beta}) vs ({a}, {b})",
                    j + 1
                );
            }
        }
    }

    #[test]
    fn rectangular_levels_are_pairs_over_contact_ratio() {
        // ε = 1.6: two pairs (2/1.6 = 1.25) around the centre, one pair (0.625) elsewhere.
        let shape = StiffnessShape::of(&rectangular_spec(1.6, 0.25)).unwrap();
        assert_eq!(shape.relative(0.25), 1.25);
        assert_eq!(shape.relative(0.25 + 0.29), 1.25);
        assert_eq!(shape.relative(0.25 + 0.31), 0.625);
        assert_eq!(shape.relative(0.75 - 3.0), 0.625);
        let e = shape.extremes();
        assert_eq!(
            (e.min, e.max, e.max_at_cycles, e.min_at_cycles),
            (0.625, 1.25, 0.25, 0.75)
        );
        assert!((e.max / e.min - 2.0).abs() < 1e-15);
        for contact_ratio in [1.01, 1.3, 1.99] {
            let e = StiffnessShape::of(&rectangular_spec(contact_ratio, 0.6))
                .unwrap()
                .extremes();
            assert!((e.max / e.min - 2.0).abs() < 1e-14, "ε = {contact_ratio}");
        }
        // ε = 2.2: three pairs over 0.2 cycles, two elsewhere.
        let e = StiffnessShape::of(&rectangular_spec(2.2, 0.0))
            .unwrap()
            .extremes();
        assert!((e.max - 3.0 / 2.2).abs() < 1e-15 && (e.min - 2.0 / 2.2).abs() < 1e-15);
        assert!(StiffnessShape::of(&rectangular_spec(2.0, 0.3))
            .unwrap()
            .is_constant());
    }

    #[test]
    fn rectangular_bad_inputs_name_their_key() {
        for contact_ratio in [1.0, 0.5, 2.6, f64::NAN, f64::INFINITY] {
            let err = StiffnessShape::of(&rectangular_spec(contact_ratio, 0.0)).unwrap_err();
            assert_eq!(err.key, "mesh_stiffness.contact_ratio");
            assert!(err.why.contains("(1, 2.5]"));
        }
        let err = StiffnessShape::of(&rectangular_spec(1.5, f64::NAN)).unwrap_err();
        assert_eq!(err.key, "mesh_stiffness.phase");
        let shape = StiffnessShape::of(&rectangular_spec(1.5, -1.75)).unwrap();
        assert_eq!(
            shape,
            StiffnessShape::Rectangular {
                contact_ratio: 1.5,
                centre: 0.25
            }
        );
    }

    #[test]
    fn fourier_trig_entry_matches_direct_trigonometric_sums() {
        let (cos, sin) = ([0.1, -0.05, 0.02, 0.01], [0.03, 0.04]);
        let shape = StiffnessShape::of(&fourier_spec(&cos, &sin)).unwrap();
        for j in 0..1000 {
            let s = j as f64 / 1000.0;
            let psi = TAU * s;
            let direct = 1.0
                + (0..4)
                    .map(|n| cos[n] * ((n + 1) as f64 * psi).cos())
                    .sum::<f64>()
                + (0..2)
                    .map(|n| sin[n] * ((n + 1) as f64 * psi).sin())
                    .sum::<f64>();
            let trig = shape.relative_trig(s, psi.sin(), psi.cos());
            assert!((trig - shape.relative(s)).abs() < 1e-14, "s = {s}");
            assert!((trig - direct).abs() < 1e-14, "s = {s}: {trig} vs {direct}");
            assert!((shape.relative(s - 5.0) - direct).abs() < 1e-13);
        }
        assert_eq!(shape.harmonics(5)[1], (-0.05, 0.04));
        assert_eq!(shape.harmonics(5)[4], (0.0, 0.0));
    }

    #[test]
    fn fourier_extremes_match_the_closed_form_of_one_harmonic() {
        // 1 + 0.3 cos ψ + 0.4 sin ψ = 1 + 0.5 cos(ψ − φ), φ = atan2(0.4, 0.3).
        let e = StiffnessShape::of(&fourier_spec(&[0.3], &[0.4]))
            .unwrap()
            .extremes();
        let peak = 0.4f64.atan2(0.3) / TAU;
        assert!(
            (e.max - 1.5).abs() < 1e-14 && (e.min - 0.5).abs() < 1e-14,
            "{e:?}"
        );
        assert!((e.max_at_cycles - peak).abs() < 1e-7);
        assert!((e.min_at_cycles - (peak + 0.5)).abs() < 1e-7);
    }

    #[test]
    fn fourier_not_positive_everywhere_is_an_error_saying_where() {
        // 1 + 1.2 cos ψ: minimum −0.2 at half a cycle.
        let err = StiffnessShape::of(&fourier_spec(&[1.2], &[])).unwrap_err();
        assert_eq!(
            (err.key.as_str(), err.value.as_str()),
            ("mesh_stiffness.cos", "[1.2]")
        );
        assert!(
            err.why.contains("-0.200 at phase 0.500 cycles"),
            "{}",
            err.why
        );
        assert!(StiffnessShape::of(&fourier_spec(&[0.99], &[])).is_ok());
    }

    #[test]
    fn fourier_list_checks_and_trailing_zeros() {
        let err = StiffnessShape::of(&fourier_spec(&[0.1, f64::NAN], &[])).unwrap_err();
        assert_eq!(err.key, "mesh_stiffness.cos");
        let err = StiffnessShape::of(&fourier_spec(&[], &[0.0; MAX_HARMONICS + 1])).unwrap_err();
        assert_eq!(err.key, "mesh_stiffness.sin");
        let shape = StiffnessShape::of(&fourier_spec(&[0.1, 0.0, 0.0], &[0.0, 0.0])).unwrap();
        assert_eq!(shape, StiffnessShape::Fourier(&[(0.1, 0.0)]));
        let shape = StiffnessShape::of(&fourier_spec(&[0.0], &[])).unwrap();
        assert_eq!(shape, StiffnessShape::Constant);
    }

    #[test]
    fn table_spec_builds_the_table_and_needs_data() {
        let phases: Vec<f64> = (0..10).map(|i| i as f64 / 10.0).collect();
        let k: Vec<f64> = phases.iter().map(|x| 2e8 + 5e7 * (TAU * x).cos()).collect();
        let spec = MeshStiffnessSpec {
            kind: StiffnessKind::Table,
            table_phase: phases.clone(),
            table_k: k.clone(),
            ..Default::default()
        };
        let StiffnessShape::Table(table) = StiffnessShape::of(&spec).unwrap() else {
            panic!("not a table");
        };
        assert_eq!(table.points(), 10);
        let e = StiffnessShape::Table(table).extremes();
        assert!((e.max * table.raw_mean() - 2.5e8).abs() < 1e-3 && e.max_at_cycles == 0.0);
        let empty = MeshStiffnessSpec {
            kind: StiffnessKind::Table,
            ..Default::default()
        };
        assert_eq!(
            StiffnessShape::of(&empty).unwrap_err().key,
            "mesh_stiffness.file"
        );
        let too_few = MeshStiffnessSpec {
            table_phase: phases[..5].to_vec(),
            table_k: k[..5].to_vec(),
            ..spec
        };
        assert_eq!(
            StiffnessShape::of(&too_few).unwrap_err().key,
            "mesh_stiffness.table"
        );
    }

    #[test]
    fn constant_shape_is_one_with_no_harmonics() {
        let shape = StiffnessShape::of(&MeshStiffnessSpec::default()).unwrap();
        assert!(shape.is_constant());
        assert_eq!(shape.relative_trig(0.3, 0.2, 0.9), 1.0);
        assert_eq!(shape.harmonics(3), vec![(0.0, 0.0); 3]);
    }
}
