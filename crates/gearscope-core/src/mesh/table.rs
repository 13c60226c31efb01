//! A user's mesh-stiffness table (k over one mesh period, typically from a loaded tooth-contact
//! analysis) as a periodic interpolant.
//!
//! Method: piecewise-cubic Hermite interpolation with the monotone slopes of Fritsch & Carlson
//! (1980), chosen as the weighted harmonic mean of the neighbouring secants of Fritsch & Butland
//! (1984) (the "PCHIP" of MATLAB and SciPy), taken periodically: the interval after the last
//! knot wraps to the first knot one cycle later. A knot where the secants change sign (a local
//! extremum, or either side flat) gets slope zero. Each cubic piece is then monotone between its
//! two knot values, so the interpolant is C1 everywhere, never overshoots the jumps of a single /
//! double-pair curve, stays within the data's range (positive for positive data) and has its
//! extremes at knots. Values are divided by the exact mean of the interpolant over the cycle
//! (from the Hermite form: ∫ piece = h(y₀ + y₁)/2 + h²(d₀ − d₁)/12), so the relative curve has
//! mean 1.

use super::{MeshError, MAX_TABLE_POINTS, MIN_TABLE_POINTS};
use std::f64::consts::TAU;

/// Knots and weights of 8-point Gauss–Legendre quadrature on [−1, 1].
const GAUSS_LEGENDRE_8: [(f64, f64); 8] = [
    (-0.9602898564975363, 0.10122853629037626),
    (-0.7966664774136267, 0.22238103445337448),
    (-0.525532409916329, 0.31370664587788727),
    (-0.1834346424956498, 0.362683783378362),
    (0.1834346424956498, 0.362683783378362),
    (0.525532409916329, 0.31370664587788727),
    (0.7966664774136267, 0.22238103445337448),
    (0.9602898564975363, 0.10122853629037626),
];

/// A periodic monotone piecewise-cubic Hermite interpolant over one mesh cycle, normalised to
/// mean 1 (see the module's method).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicTable {
    /// Knot phases [cycles], n + 1 entries: the last one is the first plus one cycle.
    phases: Vec<f64>,
    /// Relative values at the knots, n + 1 entries (the last repeats the first).
    values: Vec<f64>,
    /// Slopes of the relative values [1/cycle], n + 1 entries (the last repeats the first).
    slopes: Vec<f64>,
    /// Mean of the data's interpolant [N/m].
    raw_mean: f64,
    /// Knots equally spaced (to 1e-12 cycles): the piece is found by one multiplication.
    uniform: bool,
    /// Each piece's cubic in its local coordinate u ∈ [0, 1], [y0, m0, c2, c3] (Horner), and
    /// 1/width: evaluation without a division.
    cubics: Vec<[f64; 4]>,
    inv_width: Vec<f64>,
}

fn table_error(value: String, why: String) -> MeshError {
    MeshError {
        key: "mesh_stiffness.table".into(),
        value,
        why,
    }
}

impl PeriodicTable {
    /// The interpolant of k [N/m] at mesh phases `phase_cycles` [cycles, strictly increasing,
    /// from ≥ 0 to ≤ 1]. A last point at phase exactly 1 is the period's end: it must repeat the
    /// value at phase 0 (relative 1e-9) and is dropped; if the table starts after phase 0, it is
    /// the knot at phase 0 instead.
    pub fn new(phase_cycles: &[f64], k: &[f64]) -> Result<PeriodicTable, MeshError> {
        if phase_cycles.len() != k.len() {
            return Err(table_error(
                format!("{} phases, {} values", phase_cycles.len(), k.len()),
                "the table needs one k value per phase".into(),
            ));
        }
        if k.len() > MAX_TABLE_POINTS {
            return Err(table_error(
                format!("{} points", k.len()),
                format!("a table has at most {MAX_TABLE_POINTS} points"),
            ));
        }
        if let Some(i) = (0..k.len()).find(|&i| !phase_cycles[i].is_finite() || !k[i].is_finite()) {
            return Err(table_error(
                format!("phase {}, k {}", phase_cycles[i], k[i]),
                format!(
                    "point {} is not a finite number: every phase and k must be finite",
                    i + 1
                ),
            ));
        }
        if let Some(&first) = phase_cycles.first() {
            if first < 0.0 {
                return Err(table_error(
                    format!("phase {first}"),
                    "phases are mesh cycles in [0, 1]: the first is below 0".into(),
                ));
            }
        }
        if let Some(i) = (1..k.len()).find(|&i| !(phase_cycles[i] > phase_cycles[i - 1])) {
            return Err(table_error(
                format!("phase {} after {}", phase_cycles[i], phase_cycles[i - 1]),
                format!("phases must be strictly increasing (point {})", i + 1),
            ));
        }
        if let Some(&last) = phase_cycles.last() {
            if last > 1.0 {
                return Err(table_error(
                    format!("phase {last}"),
                    "the table covers more than one mesh period: phases must lie in [0, 1]".into(),
                ));
            }
        }
        let (mut phases, mut values) = (phase_cycles.to_vec(), k.to_vec());
        if phases.len() > 1 && phases.last() == Some(&1.0) {
            let (k_end, k_start) = (values[values.len() - 1], values[0]);
            if phases[0] == 0.0 {
                if (k_end - k_start).abs() > 1e-9 * k_start.abs().max(k_end.abs()) {
                    return Err(table_error(
                        format!("k(1) = {k_end}"),
                        format!(
                            "not periodic: k(1) = {k_end} but k(0) = {k_start}; the point at \
                             phase 1 is the period's end and must repeat the value at phase 0"
                        ),
                    ));
                }
            } else {
                phases.insert(0, 0.0);
                values.insert(0, k_end);
            }
            phases.pop();
            values.pop();
        }
        if phases.len() < MIN_TABLE_POINTS {
            return Err(table_error(
                format!("{} points", phases.len()),
                format!(
                    "a table needs at least {MIN_TABLE_POINTS} distinct points over the period \
                     (a last point at phase 1 repeating phase 0 is not counted), at most \
                     {MAX_TABLE_POINTS}"
                ),
            ));
        }
        if let Some(i) = values.iter().position(|&v| !(v > 0.0)) {
            return Err(table_error(
                format!("k = {} at phase {}", values[i], phases[i]),
                "the stiffness must be > 0 over the whole mesh period".into(),
            ));
        }
        Ok(Self::from_valid(phases, values))
    }

    /// The interpolant of checked data: n ≥ 2 knots in [0, 1), increasing, values > 0.
    fn from_valid(mut phases: Vec<f64>, mut values: Vec<f64>) -> PeriodicTable {
        let n = phases.len();
        phases.push(phases[0] + 1.0);
        values.push(values[0]);
        let width = |i: usize| phases[i + 1] - phases[i];
        let secant = |i: usize| (values[i + 1] - values[i]) / width(i);
        let mut slopes: Vec<f64> = (0..n)
            .map(|i| {
                let before = (i + n - 1) % n;
                let (h_left, h_right) = (width(before), width(i));
                let (left, right) = (secant(before), secant(i));
                if left * right > 0.0 {
                    // Fritsch–Butland weights: the secant over the shorter interval weighs more.
                    let (w_left, w_right) = (h_left + 2.0 * h_right, 2.0 * h_left + h_right);
                    (w_left + w_right) / (w_left / left + w_right / right)
                } else {
                    0.0
                }
            })
            .collect();
        slopes.push(slopes[0]);
        let raw_mean: f64 = (0..n)
            .map(|i| {
                let h = width(i);
                h * (values[i] + values[i + 1]) / 2.0 + h * h * (slopes[i] - slopes[i + 1]) / 12.0
            })
            .sum();
        let uniform = (0..n).all(|i| (phases[i] - phases[0] - i as f64 / n as f64).abs() <= 1e-12);
        values.iter_mut().for_each(|v| *v /= raw_mean);
        slopes.iter_mut().for_each(|d| *d /= raw_mean);
        let cubics = (0..n)
            .map(|i| {
                let h = phases[i + 1] - phases[i];
                let (y0, y1) = (values[i], values[i + 1]);
                let (m0, m1) = (slopes[i] * h, slopes[i + 1] * h);
                [
                    y0,
                    m0,
                    3.0 * (y1 - y0) - 2.0 * m0 - m1,
                    2.0 * (y0 - y1) + m0 + m1,
                ]
            })
            .collect();
        let inv_width = (0..n).map(|i| 1.0 / (phases[i + 1] - phases[i])).collect();
        PeriodicTable {
            phases,
            values,
            slopes,
            raw_mean,
            uniform,
            cubics,
            inv_width,
        }
    }

    /// Equal to the last bit (f64 compared by `to_bits`): what interning calls the same table.
    pub(super) fn same_bits(&self, other: &PeriodicTable) -> bool {
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        same(&self.phases, &other.phases)
            && same(&self.values, &other.values)
            && same(&self.slopes, &other.slopes)
            && self.raw_mean.to_bits() == other.raw_mean.to_bits()
            && self.uniform == other.uniform
    }

    /// Mean of the data's interpolant over the cycle [N/m] (the data's units).
    pub fn raw_mean(&self) -> f64 {
        self.raw_mean
    }

    /// Number of knots over one period (a repeated end point not counted).
    pub fn points(&self) -> usize {
        self.phases.len() - 1
    }

    /// The knots: phases [cycles, in [0, 1)] and relative values k/k̄.
    pub fn knots(&self) -> (&[f64], &[f64]) {
        let n = self.points();
        (&self.phases[..n], &self.values[..n])
    }

    /// The relative stiffness k/k̄ at mesh phase `s_cycles` (any real; wrapped into one period).
    /// The hot loop's: no call and no division (a uniform table's piece by one multiplication).
    #[inline(always)]
    pub fn relative(&self, s_cycles: f64) -> f64 {
        // ⌊s⌋ without libm: truncation, one down for negatives (|s| ≪ 2^63).
        let truncated = s_cycles as i64 as f64;
        let floor = if truncated > s_cycles {
            truncated - 1.0
        } else {
            truncated
        };
        let (t, cubic, knot, inv_width) = self.piece_of(s_cycles - floor);
        let [y0, m0, c2, c3] = cubic;
        let u = (t - knot) * inv_width;
        y0 + u * (m0 + u * (c2 + u * c3))
    }

    /// For a phase `fraction` in [0, 1] (s − ⌊s⌋): the phase moved into the knots' period, its
    /// piece's cubic [y0, m0, c2, c3], the piece's first knot and 1/width. The lockstep kernel
    /// evaluates the cubic in lane arithmetic, in the order [`Self::relative`] does.
    #[inline(always)]
    pub fn piece_of(&self, fraction: f64) -> (f64, [f64; 4], f64, f64) {
        // In [0, 1] (1 only by rounding: the end of the last piece).
        let mut t = fraction;
        if t < self.phases[0] {
            t += 1.0;
        }
        let (_, cubic, knot, inv_width) = self.piece_at(t);
        (t, cubic, knot, inv_width)
    }

    /// The piece search as a key: the piece of a phase t (in the knots' period, as
    /// [`Self::piece_of`] moves it there) is fixed by key = (t − offset)·scale, and piece i holds
    /// the keys in [`Self::piece_key_bounds`]`(i)`. Returns (offset, scale). The lockstep kernel
    /// keeps each lane's piece and looks again only when the key leaves it.
    #[inline(always)]
    pub fn piece_key(&self) -> (f64, f64) {
        if self.uniform {
            (self.phases[0], self.points() as f64)
        } else {
            (0.0, 1.0)
        }
    }

    /// The keys [lo, hi) whose piece is i, exactly as [`Self::piece_of`] chooses it (the first
    /// and last pieces open to ±∞, where its search saturates).
    pub fn piece_key_bounds(&self, i: usize) -> (f64, f64) {
        let n = self.points();
        let (lo, hi) = if self.uniform {
            (i as f64, (i + 1) as f64)
        } else {
            (self.phases[i], self.phases[i + 1])
        };
        (
            if i == 0 { f64::NEG_INFINITY } else { lo },
            if i + 1 == n { f64::INFINITY } else { hi },
        )
    }

    /// The piece of a phase t already in the knots' period, and its cubic, first knot and
    /// 1/width: the search of [`Self::piece_of`].
    #[inline(always)]
    pub fn piece_at(&self, t: f64) -> (usize, [f64; 4], f64, f64) {
        let n = self.points();
        let i = if self.uniform {
            // `as usize` saturates (NaN gives 0): never out of range after the `min`.
            (((t - self.phases[0]) * n as f64) as usize).min(n - 1)
        } else {
            self.phases[..n]
                .partition_point(|&x| x <= t)
                .saturating_sub(1)
        };
        (i, self.cubics[i], self.phases[i], self.inv_width[i])
    }

    /// Piece `i` (the last where i is past it, as `as usize` of a NaN key gives 0): its cubic,
    /// first knot and 1/width. For a uniform table i = ⌊key⌋, the search of [`Self::piece_at`].
    #[inline(always)]
    pub fn piece_numbered(&self, i: usize) -> ([f64; 4], f64, f64) {
        let i = i.min(self.points() - 1);
        (self.cubics[i], self.phases[i], self.inv_width[i])
    }

    /// Whether the knots are equally spaced (the piece by one multiplication).
    pub fn is_uniform(&self) -> bool {
        self.uniform
    }

    /// The first knot's phase [cycles]: phases below it belong to the period's end.
    #[inline(always)]
    pub fn start(&self) -> f64 {
        self.phases[0]
    }

    /// Piece `i` of the interpolant at local coordinate u ∈ [0, 1] (Hermite form, Horner).
    #[inline(always)]
    fn piece(&self, i: usize, u: f64) -> f64 {
        let [y0, m0, c2, c3] = self.cubics[i];
        y0 + u * (m0 + u * (c2 + u * c3))
    }

    /// The smallest and largest relative values (pieces are monotone: both at knots), each with
    /// its phase [cycles]: (min, min_at, max, max_at).
    pub(super) fn extremes(&self) -> (f64, f64, f64, f64) {
        let (phases, values) = self.knots();
        let (mut lo, mut hi) = (0, 0);
        for i in 1..values.len() {
            if values[i] < values[lo] {
                lo = i;
            }
            if values[i] > values[hi] {
                hi = i;
            }
        }
        (values[lo], phases[lo], values[hi], phases[hi])
    }

    /// (αₖ, βₖ), k = 1..=count, of the relative curve: s(x) = 1 + Σ αₖ cos 2πkx + βₖ sin 2πkx.
    ///
    /// Each piece is split into parts of length ℓ with 2π·count·ℓ ≤ 2 and integrated by 8-point
    /// Gauss–Legendre: for a cubic times cos/sin of phase change θ ≤ 2 over a part, the rule's
    /// error term ℓ θ¹⁶ (8!)⁴ / (17 (16!)³) · max|s| is below 1e-18, so the result is exact to
    /// rounding (≈ 1e-15). cos/sin of kθ come from the angle-addition recurrence per node.
    pub(super) fn harmonics(&self, count: usize) -> Vec<(f64, f64)> {
        let mut sums = vec![(0.0, 0.0); count];
        if count == 0 {
            return sums;
        }
        for i in 0..self.points() {
            let h = self.phases[i + 1] - self.phases[i];
            let parts = (std::f64::consts::PI * count as f64 * h).ceil().max(1.0) as usize;
            let part = h / parts as f64;
            for p in 0..parts {
                for (node, weight) in GAUSS_LEGENDRE_8 {
                    let local = (p as f64 + 0.5 * (1.0 + node)) * part;
                    // 2 (Fourier coefficient) × part/2 (Jacobian of [−1, 1] → the part).
                    let w = weight * part * self.piece(i, local / h);
                    let (sin_1, cos_1) = (TAU * (self.phases[i] + local)).sin_cos();
                    let (mut sin_k, mut cos_k) = (sin_1, cos_1);
                    for sum in sums.iter_mut() {
                        sum.0 += w * cos_k;
                        sum.1 += w * sin_k;
                        (sin_k, cos_k) =
                            (sin_k * cos_1 + cos_k * sin_1, cos_k * cos_1 - sin_k * sin_1);
                    }
                }
            }
        }
        sums
    }

    /// Reads a CSV of one mesh period: a header naming the columns `phase` (mesh cycles) and `k`
    /// (N/m), in either order, then one `phase, k` row per line. Blank lines and lines starting
    /// with `#` are skipped; whitespace around fields is allowed. Returns (phases, k) as read
    /// (checked by [`PeriodicTable::new`]).
    pub fn read_csv(text: &str) -> Result<(Vec<f64>, Vec<f64>), MeshError> {
        let bad = |number: usize, line: &str, why: &str| MeshError {
            key: "mesh_stiffness.file".into(),
            value: format!("line {number}: `{line}`"),
            why: why.into(),
        };
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, line)| (i + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
        let header_why = "the header must name the two columns `phase` (mesh cycles) and `k` \
                          (N/m), in either order, e.g. `phase,k`";
        let Some((number, header)) = rows.next() else {
            return Err(MeshError {
                key: "mesh_stiffness.file".into(),
                value: "(no lines)".into(),
                why: format!("the file is empty: {header_why}"),
            });
        };
        let names: Vec<String> = header.split(',').map(|f| f.trim().to_lowercase()).collect();
        let phase_first = match names.iter().map(String::as_str).collect::<Vec<_>>()[..] {
            ["phase", "k"] => true,
            ["k", "phase"] => false,
            _ => return Err(bad(number, header, header_why)),
        };
        let (mut phases, mut k) = (Vec::new(), Vec::new());
        for (number, line) in rows {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed: Option<Vec<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
            let Some([a, b]) = parsed.as_deref().and_then(|p| <[f64; 2]>::try_from(p).ok()) else {
                return Err(bad(
                    number,
                    line,
                    "expected two numbers separated by a comma",
                ));
            };
            let (phase, value) = if phase_first { (a, b) } else { (b, a) };
            phases.push(phase);
            k.push(value);
        }
        Ok((phases, k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth positive curve, 12 non-uniform knots.
    fn smooth_data() -> (Vec<f64>, Vec<f64>) {
        let phases = vec![
            0.0, 0.05, 0.13, 0.2, 0.31, 0.4, 0.52, 0.6, 0.66, 0.75, 0.83, 0.94,
        ];
        let k = phases
            .iter()
            .map(|&x: &f64| 3e8 * (1.0 + 0.3 * (TAU * x).sin() + 0.1 * (2.0 * TAU * x).cos()))
            .collect();
        (phases, k)
    }

    /// An LTCA-like single/double-pair curve (ε = 1.5): two levels with one-knot ramps.
    fn step_data() -> (Vec<f64>, Vec<f64>) {
        let phases: Vec<f64> = (0..16).map(|i| i as f64 / 16.0).collect();
        let k = (0..16)
            .map(|i| if (4..12).contains(&i) { 2e8 } else { 4e8 })
            .collect();
        (phases, k)
    }

    fn midpoint_mean(f: impl Fn(f64) -> f64) -> f64 {
        let n = 200_000;
        (0..n).map(|j| f((j as f64 + 0.5) / n as f64)).sum::<f64>() / n as f64
    }

    #[test]
    fn knots_are_reproduced_in_the_data_units() {
        for (phases, k) in [smooth_data(), step_data()] {
            let table = PeriodicTable::new(&phases, &k).unwrap();
            for (x, v) in phases.iter().zip(&k) {
                let got = table.relative(*x) * table.raw_mean();
                assert!((got - v).abs() <= 1e-12 * v, "k({x}) = {got}, data {v}");
            }
        }
    }

    #[test]
    fn relative_curve_has_mean_one_by_numerical_integration() {
        for (phases, k) in [smooth_data(), step_data()] {
            let table = PeriodicTable::new(&phases, &k).unwrap();
            let mean = midpoint_mean(|x| table.relative(x));
            assert!((mean - 1.0).abs() < 1e-9, "mean {mean}");
        }
    }

    #[test]
    fn constant_table_has_its_value_as_raw_mean() {
        let phases: Vec<f64> = (0..9).map(|i| i as f64 / 9.0).collect();
        let table = PeriodicTable::new(&phases, &[5e8; 9]).unwrap();
        assert!((table.raw_mean() - 5e8).abs() < 1e-6);
        assert!((table.relative(0.123) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn interpolant_is_c1_at_every_knot_including_the_wrap() {
        let (phases, k) = smooth_data();
        let table = PeriodicTable::new(&phases, &k).unwrap();
        let step = 1e-7;
        for &x in &phases {
            let left = (table.relative(x) - table.relative(x - step)) / step;
            let right = (table.relative(x + step) - table.relative(x)) / step;
            assert!(
                (left - right).abs() < 1e-4,
                "slope jump at {x}: {left} vs {right}"
            );
        }
    }

    #[test]
    fn step_table_does_not_overshoot_its_data() {
        let (phases, k) = step_data();
        let table = PeriodicTable::new(&phases, &k).unwrap();
        let (lo, hi) = (2e8 / table.raw_mean(), 4e8 / table.raw_mean());
        for j in 0..10_000 {
            let v = table.relative(j as f64 / 10_000.0);
            assert!(
                v >= lo * (1.0 - 1e-14) && v <= hi * (1.0 + 1e-14),
                "{v} outside [{lo}, {hi}]"
            );
        }
        let (min, _, max, _) = table.extremes();
        assert_eq!((min, max), (lo, hi));
    }

    #[test]
    fn phase_wraps_periodically() {
        let (phases, k) = smooth_data();
        let table = PeriodicTable::new(&phases, &k).unwrap();
        for s in [0.0, 0.01, 0.37, 0.5, 0.97, 0.9999] {
            let base = table.relative(s);
            assert!((table.relative(s + 3.0) - base).abs() < 1e-13);
            assert!((table.relative(s - 2.0) - base).abs() < 1e-13);
        }
    }

    #[test]
    fn uniform_and_searched_lookups_agree() {
        let (phases, k) = step_data();
        let uniform = PeriodicTable::new(&phases, &k).unwrap();
        assert!(uniform.uniform);
        let searched = PeriodicTable {
            uniform: false,
            ..uniform.clone()
        };
        for j in 0..1000 {
            let s = j as f64 / 997.0 - 0.3;
            assert!((uniform.relative(s) - searched.relative(s)).abs() < 1e-14);
        }
    }

    #[test]
    fn table_starting_after_zero_wraps_through_the_start() {
        let phases: Vec<f64> = (0..10).map(|i| 0.05 + i as f64 / 10.0).collect();
        let k: Vec<f64> = phases.iter().map(|x| 2.0 + (TAU * x).cos()).collect();
        let table = PeriodicTable::new(&phases, &k).unwrap();
        let mean = midpoint_mean(|x| table.relative(x));
        assert!((mean - 1.0).abs() < 1e-9);
        assert!((table.relative(0.95 + 0.05) - table.relative(0.0)).abs() < 1e-15);
    }

    #[test]
    fn harmonics_match_a_numerical_fourier_integral() {
        for (phases, k) in [smooth_data(), step_data()] {
            let table = PeriodicTable::new(&phases, &k).unwrap();
            let got = table.harmonics(6);
            for (j, (alpha, beta)) in got.iter().enumerate() {
                let w = TAU * (j + 1) as f64;
                let a = 2.0 * midpoint_mean(|x| table.relative(x) * (w * x).cos());
                let b = 2.0 * midpoint_mean(|x| table.relative(x) * (w * x).sin());
                assert!(
                    (alpha - a).abs() < 1e-9 && (beta - b).abs() < 1e-9,
                    "k = {}",
                    j + 1
                );
            }
        }
    }

    fn error_of(phases: &[f64], k: &[f64]) -> MeshError {
        let err = PeriodicTable::new(phases, k).unwrap_err();
        assert_eq!(err.key, "mesh_stiffness.table");
        err
    }

    #[test]
    fn bad_tables_are_errors_naming_the_key() {
        let (phases, k) = smooth_data();
        assert!(error_of(&phases[..7], &k[..7]).why.contains("at least 8"));
        assert!(error_of(&phases, &k[..11])
            .why
            .contains("one k value per phase"));
        let mut nan = k.clone();
        nan[3] = f64::NAN;
        assert!(error_of(&phases, &nan).why.contains("finite"));
        let mut unordered = phases.clone();
        unordered.swap(4, 5);
        assert!(error_of(&unordered, &k).why.contains("strictly increasing"));
        let mut negative_start = phases.clone();
        negative_start[0] = -0.01;
        assert!(error_of(&negative_start, &k).why.contains("below 0"));
        let mut beyond = phases.clone();
        beyond[11] = 1.2;
        assert!(error_of(&beyond, &k)
            .why
            .contains("more than one mesh period"));
        let mut zero = k.clone();
        zero[6] = 0.0;
        let err = error_of(&phases, &zero);
        assert!(
            err.value.contains("at phase 0.52") && err.why.contains("> 0"),
            "{err}"
        );
        let (mut closed_phases, mut closed_k) = (phases.clone(), k.clone());
        closed_phases.push(1.0);
        closed_k.push(k[0] * 1.01);
        assert!(error_of(&closed_phases, &closed_k)
            .why
            .contains("not periodic"));
        let too_many = vec![1.0; MAX_TABLE_POINTS + 1];
        assert!(error_of(&too_many, &too_many).why.contains("at most"));
    }

    #[test]
    fn repeated_end_point_at_phase_one_is_dropped() {
        let (mut phases, mut k) = smooth_data();
        let open = PeriodicTable::new(&phases, &k).unwrap();
        phases.push(1.0);
        k.push(k[0]);
        let closed = PeriodicTable::new(&phases, &k).unwrap();
        assert_eq!(closed.points(), 12);
        assert_eq!(open, closed);
    }

    #[test]
    fn csv_reads_either_column_order_with_comments_and_spaces() {
        let text = "# from an LTCA run\n  k , phase \n\n1e8, 0.0\n# mid\n 2e8 ,0.5\n";
        assert_eq!(
            PeriodicTable::read_csv(text).unwrap(),
            (vec![0.0, 0.5], vec![1e8, 2e8])
        );
        let text = "phase,k\n0.25,3e8\n";
        assert_eq!(
            PeriodicTable::read_csv(text).unwrap(),
            (vec![0.25], vec![3e8])
        );
    }

    #[test]
    fn csv_bad_line_names_its_number_and_text() {
        let err = PeriodicTable::read_csv("phase,k\n0.0,1e8\n0.1;2e8\n").unwrap_err();
        assert_eq!(err.value, "line 3: `0.1;2e8`");
        let err = PeriodicTable::read_csv("phase,k\n0.0,1e8,7\n").unwrap_err();
        assert!(err.value.starts_with("line 2"));
        let err = PeriodicTable::read_csv("# c\nangle,k\n").unwrap_err();
        assert!(err.value.starts_with("line 2") && err.why.contains("`phase`"));
    }
}
