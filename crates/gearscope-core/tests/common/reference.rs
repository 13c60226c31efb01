//! Independent reference solutions for the time-varying mesh stiffness checks (issue #23).
//!
//! Plain `std` Rust that shares no code with the simulator, so that a test comparing the two
//! compares two methods, not one method with itself:
//! - the rectangular mesh stiffness of a spur pair with contact ratio 1 < ε < 2 and its Fourier
//!   series in closed form;
//! - the exact Floquet multipliers of the linear parametric oscillator
//!   x'' + 2ζx' + k̄·s(τ)·x = 0 with that piecewise-constant s: each constant piece has a 2×2
//!   transition matrix in closed form (a matrix exponential), their ordered product over one
//!   mesh period is the monodromy matrix, its eigenvalues the multipliers;
//! - the instability tongues of that oscillator (scan in the mesh frequency Ω and bisection);
//! - the Kahraman–Singh single-DOF gear pair x'' + 2ζx' + f(x) = F_m + F_a·Ω²·cos Ωτ with the
//!   dead zone f of half-width 1: its linear (no-separation) solution with the closed-form
//!   contact-loss frequencies, and a one-term harmonic balance with the exact describing
//!   functions of the dead zone (mean and first harmonic of f(x_m + X cos θ)).
//!
//! Everything is non-dimensional: τ is time in units of 1/ω_n, Ω the mesh (or forcing)
//! frequency in units of ω_n, one mesh period T = 2π/Ω, the mesh phase u = Ωτ/2π in cycles
//! with u = 0 at τ = 0.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};

/// A 2×2 matrix, row major: `m[row][column]`, acting on the state (x, x').
pub type Mat2 = [[f64; 2]; 2];

/// Interval bisection stops below this width in Ω (the endpoints are then within 5e-10).
const BISECTION_WIDTH: f64 = 1e-9;

// ---- 1. Rectangular mesh stiffness ----

/// Relative rectangular mesh stiffness s at mesh phase `phase_cycles`: 2/ε inside the
/// double-pair zone (length ε − 1 cycles, centred at `centre_cycles`), 1/ε in the single-pair
/// zone, so that its mean over a cycle is 1. Method: distance to the centre modulo one cycle.
pub fn rectangular_stiffness(eps: f64, centre_cycles: f64, phase_cycles: f64) -> f64 {
    let half_double = 0.5 * (eps - 1.0);
    let from_centre = (phase_cycles - centre_cycles).rem_euclid(1.0);
    if from_centre < half_double || from_centre > 1.0 - half_double {
        2.0 / eps
    } else {
        1.0 / eps
    }
}

/// Closed-form Fourier coefficients (a_n, b_n) of the rectangular stiffness,
/// s(τ) = 1 + Σ a_n cos nΩτ + b_n sin nΩτ. Method: s = 1/ε + (1/ε)·(indicator of the double
/// zone); the indicator of an interval of length d centred at c has cosine and sine
/// coefficients (2/πn)·sin(πnd)·(cos 2πnc, sin 2πnc), so with d = ε − 1:
/// a_n = (2/(πnε))·sin(πn(ε−1))·cos(2πnc), b_n = (2/(πnε))·sin(πn(ε−1))·sin(2πnc).
/// `n = 0` returns the mean (1, 0).
pub fn rectangular_fourier(eps: f64, centre_cycles: f64, n: usize) -> (f64, f64) {
    if n == 0 {
        return (1.0, 0.0);
    }
    let nf = n as f64;
    let amplitude = 2.0 / (PI * nf * eps) * (PI * nf * (eps - 1.0)).sin();
    let angle = TAU * nf * centre_cycles;
    (amplitude * angle.cos(), amplitude * angle.sin())
}

/// The constant pieces of the rectangular stiffness over one mesh cycle in time order from
/// phase 0: (length in cycles, relative stiffness). Lengths sum to 1; empty pieces are left out.
pub fn rectangular_pieces(eps: f64, centre_cycles: f64) -> Vec<(f64, f64)> {
    let double_length = eps - 1.0;
    let (single, double) = (1.0 / eps, 2.0 / eps);
    let start = (centre_cycles - 0.5 * double_length).rem_euclid(1.0);
    let end = start + double_length;
    let pieces = if end <= 1.0 {
        [
            (start, single),
            (double_length, double),
            (1.0 - end, single),
        ]
    } else {
        // The double zone wraps through phase 0.
        [
            (end - 1.0, double),
            (start - (end - 1.0), single),
            (1.0 - start, double),
        ]
    };
    pieces
        .into_iter()
        .filter(|&(length, _)| length > 0.0)
        .collect()
}

// ---- 2–3. Exact Floquet multipliers and instability tongues ----

/// Product a·b of two 2×2 matrices.
pub fn mat2_mul(a: Mat2, b: Mat2) -> Mat2 {
    let entry = |i: usize, j: usize| a[i][0] * b[0][j] + a[i][1] * b[1][j];
    [[entry(0, 0), entry(0, 1)], [entry(1, 0), entry(1, 1)]]
}

/// Transition matrix exp(A·h) of x'' + 2ζx' + k·x = 0 over a duration h, A = [[0,1],[−k,−2ζ]].
/// Method: A = −ζI + B with B = [[ζ,1],[−k,−ζ]] and B² = (ζ² − k)·I, so
/// exp(Ah) = e^{−ζh}·(C·I + S·B) with C, S = cos(ωh), sin(ωh)/ω (ω² = k − ζ², underdamped),
/// 1, h (critical) or cosh(rh), sinh(rh)/r (r² = ζ² − k, overdamped). The overdamped case is
/// written with exp_m1 as e^{−(r+ζ)h}·(…), which has no cancellation for small rh and no
/// overflow of cosh for large rh; sin(ωh)/ω is accurate for small ω as it stands.
pub fn constant_stiffness_transition(k: f64, zeta: f64, h: f64) -> Mat2 {
    let q = zeta * zeta - k;
    // (e^{−ζh}·C, e^{−ζh}·S)
    let (c, s) = if q > 0.0 {
        let r = q.sqrt();
        let decay = (-(r + zeta) * h).exp();
        let grow_m1 = (2.0 * r * h).exp_m1();
        (decay * (1.0 + 0.5 * grow_m1), decay * grow_m1 / (2.0 * r))
    } else if q < 0.0 {
        let w = (-q).sqrt();
        let decay = (-zeta * h).exp();
        (decay * (w * h).cos(), decay * (w * h).sin() / w)
    } else {
        let decay = (-zeta * h).exp();
        (decay, decay * h)
    };
    [[c + zeta * s, s], [-k * s, c - zeta * s]]
}

/// Monodromy matrix Φ(T), T = 2π/Ω, of x'' + 2ζx' + k̄·s(τ)·x = 0 with the rectangular s.
/// Method: the ordered product of the exact transition matrices of the constant pieces (a
/// later piece multiplies from the left), starting at mesh phase 0.
pub fn rectangular_monodromy(
    k_mean: f64,
    zeta: f64,
    omega: f64,
    eps: f64,
    centre_cycles: f64,
) -> [[f64; 2]; 2] {
    let period = TAU / omega;
    rectangular_pieces(eps, centre_cycles).into_iter().fold(
        [[1.0, 0.0], [0.0, 1.0]],
        |acc, (length, relative)| {
            mat2_mul(
                constant_stiffness_transition(k_mean * relative, zeta, length * period),
                acc,
            )
        },
    )
}

/// The two eigenvalues (re, im) of a real 2×2 matrix, largest modulus first. Method: the
/// discriminant as (a − d)² + 4bc (no cancellation of tr² − 4·det), the larger real root
/// (tr ± √disc)/2 with the sign of tr and the other as det/μ₁ (Vieta). A defective matrix
/// (double root) gets its eigenvalues only to about √(machine epsilon), as any method does.
pub fn floquet_multipliers(m: [[f64; 2]; 2]) -> [(f64, f64); 2] {
    let trace = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = (m[0][0] - m[1][1]).powi(2) + 4.0 * m[0][1] * m[1][0];
    if disc >= 0.0 {
        let big = 0.5 * (trace + disc.sqrt().copysign(trace));
        let small = if big != 0.0 { det / big } else { 0.0 };
        [(big, 0.0), (small, 0.0)]
    } else {
        let imag = 0.5 * (-disc).sqrt();
        [(0.5 * trace, imag), (0.5 * trace, -imag)]
    }
}

/// Largest Floquet growth rate ln|μ_max| / T per unit τ of the rectangular-stiffness
/// oscillator (what a simulator measures as the growth rate of a small perturbation).
pub fn max_floquet_growth_rate(
    k_mean: f64,
    zeta: f64,
    omega: f64,
    eps: f64,
    centre_cycles: f64,
) -> f64 {
    let monodromy = rectangular_monodromy(k_mean, zeta, omega, eps, centre_cycles);
    let largest = floquet_multipliers(monodromy)
        .iter()
        .map(|&(re, im)| re.hypot(im))
        .fold(0.0, f64::max);
    largest.ln() * omega / TAU
}

/// Instability margin |tr Φ| − (1 + e^{−2ζT}): positive exactly where |μ_max| > 1. Why it is
/// equivalent: det Φ = e^{−2ζT} =: D ≤ 1 (Liouville); complex multipliers have |μ| = √D ≤ 1;
/// real ones are roots of μ² − |tr|·μ + D with the sign of tr, and the larger exceeds 1 iff that
/// polynomial is negative at 1, i.e. |tr| > 1 + D. Unlike ln|μ_max| it is not a rounding-noise
/// zero in the stable zones of the undamped case, so bisection on its sign is clean.
pub fn instability_margin(k_mean: f64, zeta: f64, eps: f64, centre: f64, omega: f64) -> f64 {
    let m = rectangular_monodromy(k_mean, zeta, omega, eps, centre);
    (m[0][0] + m[1][1]).abs() - (1.0 + (-2.0 * zeta * TAU / omega).exp())
}

/// Intervals of the mesh frequency Ω in [omega_from, omega_to] where the trivial solution is
/// unstable (|μ_max| > 1). Method: the sign of [`instability_margin`] on `points` equally spaced
/// Ω (ends included), each change of sign refined by bisection to 1e-9. An interval open at an
/// end of the scan is reported with that end. A tongue narrower than the scan step can be missed.
pub fn unstable_intervals(
    k_mean: f64,
    zeta: f64,
    eps: f64,
    centre: f64,
    omega_from: f64,
    omega_to: f64,
    points: usize,
) -> Vec<(f64, f64)> {
    let mut intervals = Vec::new();
    if points < 2
        || omega_from.is_nan()
        || omega_from <= 0.0
        || omega_to.is_nan()
        || omega_to <= omega_from
    {
        return intervals;
    }
    let unstable = |omega: f64| instability_margin(k_mean, zeta, eps, centre, omega) > 0.0;
    let step = (omega_to - omega_from) / (points - 1) as f64;
    let at = |i: usize| {
        if i + 1 == points {
            omega_to
        } else {
            omega_from + step * i as f64
        }
    };
    // Bisection between a (state `state_a`) and b (the other state): the switching point.
    let refine = |mut a: f64, mut b: f64, state_a: bool| {
        while (b - a).abs() > BISECTION_WIDTH {
            let mid = 0.5 * (a + b);
            if unstable(mid) == state_a {
                a = mid;
            } else {
                b = mid;
            }
        }
        0.5 * (a + b)
    };
    let mut previous = unstable(omega_from);
    let mut open_since = if previous { Some(omega_from) } else { None };
    for i in 1..points {
        let current = unstable(at(i));
        if current != previous {
            let edge = refine(at(i - 1), at(i), previous);
            if current {
                open_since = Some(edge);
            } else if let Some(start) = open_since.take() {
                intervals.push((start, edge));
            }
        }
        previous = current;
    }
    if let Some(start) = open_since {
        intervals.push((start, omega_to));
    }
    intervals
}

/// First-order estimate of the principal tongue (around Ω = 2√k̄) of
/// x'' + 2ζx' + k̄(1 + c₁cos(Ωτ − ψ) + …)x = 0, c₁ = |first harmonic| of s, or `None` where
/// damping closes it. Method: averaging with x = A cos(Ωτ/2) + B sin(Ωτ/2) (in time √k̄·τ)
/// gives the slow-flow exponents −ζ' ± ½√((c₁/2)² − δ²), δ = 1 − Ω'²/4 ≈ 2 − Ω', Ω' = Ω/√k̄,
/// ζ' = ζ/√k̄; the edges are Ω' = 2 ± √((c₁/2)² − 4ζ'²): half-width c₁/2 undamped, and the
/// growth rate at the centre √k̄·(c₁/4 − ζ') (the damped Mathieu equation; Nayfeh & Mook,
/// Nonlinear Oscillations, 1979, ch. 5).
pub fn principal_tongue_estimate(
    k_mean: f64,
    zeta: f64,
    eps: f64,
    centre: f64,
) -> Option<(f64, f64)> {
    let (a1, b1) = rectangular_fourier(eps, centre, 1);
    let natural = k_mean.sqrt();
    let zeta_scaled = zeta / natural;
    let half_width_sq = (0.5 * a1.hypot(b1)).powi(2) - 4.0 * zeta_scaled * zeta_scaled;
    if half_width_sq <= 0.0 {
        return None;
    }
    let half_width = half_width_sq.sqrt();
    Some((natural * (2.0 - half_width), natural * (2.0 + half_width)))
}

// ---- 4a. Kahraman–Singh SDOF, linear (no separation) solution ----

/// Dead zone of half-width 1: x − 1 for x > 1, 0 for |x| ≤ 1, x + 1 for x < −1.
pub fn dead_zone(x: f64) -> f64 {
    if x > 1.0 {
        x - 1.0
    } else if x < -1.0 {
        x + 1.0
    } else {
        0.0
    }
}

/// Amplitude X of the linear (always in contact) response x = 1 + F_m + X cos(Ωτ − φ) to the
/// transmission-error forcing F_a·Ω²·cos Ωτ: X = F_a Ω² / √((1 − Ω²)² + (2ζΩ)²).
pub fn ks_linear_amplitude(zeta: f64, f_alt: f64, omega: f64) -> f64 {
    ks_linear_amplitude_force(zeta, f_alt * omega * omega, omega)
}

/// Amplitude X of the linear response to the force form F_a·cos Ωτ:
/// X = F_a / √((1 − Ω²)² + (2ζΩ)²).
pub fn ks_linear_amplitude_force(zeta: f64, f_alt: f64, omega: f64) -> f64 {
    let w = omega * omega;
    f_alt.abs() / ((1.0 - w).powi(2) + 4.0 * zeta * zeta * w).sqrt()
}

/// Ω > 0 where the linear solution (transmission-error forcing) just loses contact, X(Ω) = F_m,
/// sorted. Method: squaring, F_a²w² = F_m²((1 − w)² + 4ζ²w) with w = Ω², i.e. the quadratic
/// (F_m² − F_a²)w² + F_m²(4ζ² − 2)w + F_m² = 0 (a quartic in Ω, quadratic in Ω²), solved by
/// [`positive_quadratic_roots`]. Contact on the drive flank needs F_m > 0: none otherwise.
pub fn ks_linear_contact_loss(zeta: f64, f_mean: f64, f_alt: f64) -> Vec<f64> {
    if f_mean.is_nan() || f_mean <= 0.0 {
        return Vec::new();
    }
    let fm2 = f_mean * f_mean;
    let leading = (f_mean - f_alt.abs()) * (f_mean + f_alt.abs());
    let squares = positive_quadratic_roots(leading, fm2 * (4.0 * zeta * zeta - 2.0), fm2);
    squares.into_iter().map(f64::sqrt).collect()
}

/// As [`ks_linear_contact_loss`] for the force form F_a·cos Ωτ: F_a² = F_m²((1 − w)² + 4ζ²w),
/// i.e. F_m²w² + F_m²(4ζ² − 2)w + (F_m² − F_a²) = 0.
pub fn ks_linear_contact_loss_force(zeta: f64, f_mean: f64, f_alt: f64) -> Vec<f64> {
    if f_mean.is_nan() || f_mean <= 0.0 {
        return Vec::new();
    }
    let fm2 = f_mean * f_mean;
    let constant = (f_mean - f_alt.abs()) * (f_mean + f_alt.abs());
    let squares = positive_quadratic_roots(fm2, fm2 * (4.0 * zeta * zeta - 2.0), constant);
    squares.into_iter().map(f64::sqrt).collect()
}

/// Real roots w > 0 of a·w² + b·w + c = 0, ascending, a double root once. Method: the stable
/// pair q = −(b + sign(b)·√(b² − 4ac))/2, roots q/a and c/q (no cancellation); a = 0 exactly
/// falls back to the linear root −c/b.
pub fn positive_quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let mut roots = Vec::new();
    if a == 0.0 {
        if b != 0.0 {
            roots.push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let q = -0.5 * (b + disc.sqrt().copysign(b));
            roots.push(q / a);
            if q != 0.0 {
                roots.push(c / q);
            }
        }
    }
    roots.retain(|w| w.is_finite() && *w > 0.0);
    roots.sort_by(f64::total_cmp);
    roots.dedup();
    roots
}

// ---- 4b. Kahraman–Singh SDOF, one-term harmonic balance ----

/// Mean and first cosine harmonic of f(x_m + X cos θ) over one cycle, f the dead zone, with
/// their partial derivatives: f(x_m + X cos θ) ≈ `mean` + `first`·cos θ + ….
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadZoneHarmonics {
    pub mean: f64,
    pub first: f64,
    pub d_mean_d_x_mean: f64,
    pub d_mean_d_amplitude: f64,
    pub d_first_d_x_mean: f64,
    pub d_first_d_amplitude: f64,
}

/// Ramp max(0, c + X cos θ): (M0, M1, ∂M0/∂c, ∂M0/∂X, ∂M1/∂c, ∂M1/∂X) with
/// M0 = (1/2π)∫ ramp dθ and M1 = (1/π)∫ ramp·cos θ dθ. Method: with u = c/X the ramp is
/// positive for |θ| < α, α = π/2 + arcsin u; M0 = (X/π)(uα + √(1−u²)),
/// M1 = (X/π)(α + u√(1−u²)); ∂M0/∂c = α/π, ∂M0/∂X = √(1−u²)/π, ∂M1/∂c = 2√(1−u²)/π,
/// ∂M1/∂X = (α − u√(1−u²))/π (integrals of the indicator against 1, cos θ, cos²θ). All of
/// them are continuous in (c, X) for X > 0.
fn ramp_harmonics(c: f64, amplitude: f64) -> [f64; 6] {
    let never = [0.0; 6];
    if amplitude <= 0.0 {
        return if c > 0.0 {
            [c, 0.0, 1.0, 0.0, 0.0, 1.0]
        } else {
            never
        };
    }
    let u = c / amplitude;
    if u >= 1.0 {
        return [c, amplitude, 1.0, 0.0, 0.0, 1.0];
    }
    if u <= -1.0 {
        return never;
    }
    let root = ((1.0 - u) * (1.0 + u)).sqrt();
    let alpha = 0.5 * PI + u.asin();
    [
        amplitude * (u * alpha + root) / PI,
        amplitude * (alpha + u * root) / PI,
        alpha / PI,
        root / PI,
        2.0 * root / PI,
        (alpha - u * root) / PI,
    ]
}

/// Exact describing functions of the dead zone for x = x_m + X cos θ, any x_m and X ≥ 0
/// (no impact, one-sided and two-sided impacts). Method: f(x) = ramp(x − 1) − ramp(−1 − x);
/// the second ramp, with θ → θ + π, is ramp(−1 − x_m + X cos θ) with its cosine harmonic of
/// opposite sign; each ramp from the arcsin/√ closed forms of the clipped cosine.
pub fn dead_zone_describing(x_mean: f64, amplitude: f64) -> DeadZoneHarmonics {
    let drive = ramp_harmonics(x_mean - 1.0, amplitude);
    let back = ramp_harmonics(-1.0 - x_mean, amplitude);
    DeadZoneHarmonics {
        mean: drive[0] - back[0],
        first: drive[1] + back[1],
        d_mean_d_x_mean: drive[2] + back[2],
        d_mean_d_amplitude: drive[3] - back[3],
        d_first_d_x_mean: drive[4] - back[4],
        d_first_d_amplitude: drive[5] + back[5],
    }
}

/// Harmonic-balance residuals of x = x_m + X cos(Ωτ − φ) in x'' + 2ζx' + f(x) = F_m + P cos Ωτ
/// and their Jacobian in (x_m, X): r₁ = mean(f) − F_m, r₂ = √((F₁ − Ω²X)² + (2ζΩX)²) − P (the
/// cos θ and sin θ balances F₁ − Ω²X = P cos φ and 2ζΩX = P sin φ with φ eliminated).
fn hb_residual(
    zeta: f64,
    f_mean: f64,
    forcing: f64,
    omega: f64,
    x_mean: f64,
    amp: f64,
) -> ([f64; 2], Mat2) {
    let df = dead_zone_describing(x_mean, amp);
    let in_phase = df.first - omega * omega * amp;
    let quadrature = 2.0 * zeta * omega * amp;
    let norm = in_phase.hypot(quadrature).max(f64::MIN_POSITIVE);
    let residual = [df.mean - f_mean, norm - forcing];
    let jacobian = [
        [df.d_mean_d_x_mean, df.d_mean_d_amplitude],
        [
            in_phase * df.d_first_d_x_mean / norm,
            (in_phase * (df.d_first_d_amplitude - omega * omega) + quadrature * 2.0 * zeta * omega)
                / norm,
        ],
    ];
    (residual, jacobian)
}

/// One harmonic-balance solution (x_m, X) near `start` for the forcing amplitude P (P = F_a·Ω²
/// for the transmission-error form, F_a for the force form). Method: Newton on (x_m, X) with
/// the analytic Jacobian, steps capped and halved until the residual decreases, X kept > 0;
/// `None` if |r| ≤ 1e-12·(1 + |F_m| + P) is not reached in 60 iterations. A local method:
/// from a start far from any solution, or beyond the fold where a branch ends, it fails.
pub fn ks_harmonic_balance_solve(
    zeta: f64,
    f_mean: f64,
    forcing: f64,
    omega: f64,
    start: (f64, f64),
) -> Option<(f64, f64)> {
    let tolerance = 1e-12 * (1.0 + f_mean.abs() + forcing.abs());
    let (mut x_mean, mut amp) = start;
    if amp.is_nan() || amp <= 0.0 || !x_mean.is_finite() {
        return None;
    }
    let (mut residual, mut jacobian) = hb_residual(zeta, f_mean, forcing, omega, x_mean, amp);
    let mut size = residual[0].hypot(residual[1]);
    for _ in 0..60 {
        if size <= tolerance {
            return Some((x_mean, amp));
        }
        let det = jacobian[0][0] * jacobian[1][1] - jacobian[0][1] * jacobian[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dx = (residual[0] * jacobian[1][1] - residual[1] * jacobian[0][1]) / det;
        let da = (jacobian[0][0] * residual[1] - jacobian[1][0] * residual[0]) / det;
        // A full step from a poor guess can jump to a distant flat region of the dead zone:
        // X changes by at most half itself per step, x_m by at most X/2 + 0.1.
        let mut fraction = 1.0_f64
            .min(0.5 * amp / da.abs())
            .min((0.5 * amp + 0.1) / dx.abs());
        loop {
            let (tx, ta) = (x_mean - fraction * dx, amp - fraction * da);
            if ta > 0.0 {
                let (r, j) = hb_residual(zeta, f_mean, forcing, omega, tx, ta);
                let s = r[0].hypot(r[1]);
                if s < size {
                    (x_mean, amp, residual, jacobian, size) = (tx, ta, r, j, s);
                    break;
                }
            }
            fraction *= 0.5;
            if fraction < 1e-10 {
                return None;
            }
        }
    }
    (size <= tolerance).then_some((x_mean, amp))
}

/// Phase φ of the harmonic-balance response x = x_m + X cos(Ωτ − φ) relative to the forcing
/// cos Ωτ: φ = atan2(2ζΩX, F₁ − Ω²X). Initial state on the orbit: x(0) = x_m + X cos φ,
/// x'(0) = ΩX sin φ.
pub fn ks_harmonic_balance_phase(zeta: f64, omega: f64, x_mean: f64, amplitude: f64) -> f64 {
    let df = dead_zone_describing(x_mean, amplitude);
    (2.0 * zeta * omega * amplitude).atan2(df.first - omega * omega * amplitude)
}

/// Harmonic-balance branch of the transmission-error form (P = F_a·Ω²) along `omegas`: (x_m, X)
/// per Ω, `None` where Newton fails. Method: natural-parameter continuation: Newton from the
/// secant predictor of the last two solutions, else from the last solution (`start` for the
/// first Ω). Past a fold it fails or lands on another branch: check with
/// [`ks_harmonic_balance_all`].
pub fn ks_harmonic_balance_branch(
    zeta: f64,
    f_mean: f64,
    f_alt: f64,
    omegas: &[f64],
    start: (f64, f64),
) -> Vec<Option<(f64, f64)>> {
    hb_branch(zeta, f_mean, omegas, start, |omega| {
        f_alt.abs() * omega * omega
    })
}

/// As [`ks_harmonic_balance_branch`] for the force form (P = F_a).
pub fn ks_harmonic_balance_branch_force(
    zeta: f64,
    f_mean: f64,
    f_alt: f64,
    omegas: &[f64],
    start: (f64, f64),
) -> Vec<Option<(f64, f64)>> {
    hb_branch(zeta, f_mean, omegas, start, |_| f_alt.abs())
}

fn hb_branch(
    zeta: f64,
    f_mean: f64,
    omegas: &[f64],
    start: (f64, f64),
    forcing: impl Fn(f64) -> f64,
) -> Vec<Option<(f64, f64)>> {
    let mut out = Vec::with_capacity(omegas.len());
    // The last two converged points (Ω, x_m, X), most recent last.
    let mut known: Vec<(f64, f64, f64)> = Vec::new();
    for &omega in omegas {
        let last = known.last().map_or(start, |&(_, x, a)| (x, a));
        let predictor = match *known.as_slice() {
            [.., (o1, x1, a1), (o2, x2, a2)] if o2 != o1 => {
                let t = (omega - o2) / (o2 - o1);
                Some((x2 + t * (x2 - x1), a2 + t * (a2 - a1)))
            }
            _ => None,
        };
        let p = forcing(omega);
        let solution = predictor
            .and_then(|guess| ks_harmonic_balance_solve(zeta, f_mean, p, omega, guess))
            .or_else(|| ks_harmonic_balance_solve(zeta, f_mean, p, omega, last));
        if let Some((x, a)) = solution {
            known.push((omega, x, a));
            if known.len() > 2 {
                known.remove(0);
            }
        }
        out.push(solution);
    }
    out
}

/// The mean x_m with mean(f(x_m + X cos θ)) = F_m for a given X ≥ 0. Method: bisection (the
/// mean of f is nondecreasing in x_m) in [−1 − X − |F_m|, 1 + X + |F_m|], where it runs from
/// ≤ −|F_m| to ≥ |F_m|.
pub fn ks_mean_for_amplitude(f_mean: f64, amplitude: f64) -> f64 {
    let reach = 1.0 + amplitude + f_mean.abs();
    let (mut lo, mut hi) = (-reach, reach);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if dead_zone_describing(mid, amplitude).mean < f_mean {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// All harmonic-balance solutions (x_m, X) at one Ω with X in (0, amplitude_max], ascending in
/// X, for the forcing amplitude P. Method (independent of the Newton continuation): for each X
/// the mean balance fixes x_m ([`ks_mean_for_amplitude`]); the first-harmonic residual r₂(X) is
/// sampled at `samples` points, each sign change bisected and then polished by Newton. A pair of
/// roots closer than amplitude_max/samples can be missed.
pub fn ks_harmonic_balance_all(
    zeta: f64,
    f_mean: f64,
    forcing: f64,
    omega: f64,
    amplitude_max: f64,
    samples: usize,
) -> Vec<(f64, f64)> {
    let r2 = |amp: f64| {
        let x = ks_mean_for_amplitude(f_mean, amp);
        hb_residual(zeta, f_mean, forcing, omega, x, amp).0[1]
    };
    let mut solutions = Vec::new();
    if samples < 2 || amplitude_max.is_nan() || amplitude_max <= 0.0 {
        return solutions;
    }
    let at = |i: usize| amplitude_max * (i as f64 + 0.5) / samples as f64;
    let mut previous = r2(at(0));
    for i in 1..samples {
        let current = r2(at(i));
        if (previous > 0.0) != (current > 0.0) {
            let (mut lo, mut hi, lo_positive) = (at(i - 1), at(i), previous > 0.0);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if (r2(mid) > 0.0) == lo_positive {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let amp = 0.5 * (lo + hi);
            let bracketed = (ks_mean_for_amplitude(f_mean, amp), amp);
            let polished = ks_harmonic_balance_solve(zeta, f_mean, forcing, omega, bracketed);
            solutions.push(polished.unwrap_or(bracketed));
        }
        previous = current;
    }
    solutions
}
