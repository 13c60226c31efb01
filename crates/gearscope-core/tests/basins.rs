//! Basins of attraction against what is known without the code:
//! - the symmetry of the Duffing oscillator x'' + 2ζx' + x + γx³ = F cos Ωt: S(x, t) =
//!   (−x, t + T/2) maps solutions to solutions, so the basins of the section at phase ½ are
//!   those of phase 0 turned through 180° (cell (i, j) ↦ (n−1−i, n−1−j) on a grid symmetric
//!   about 0), each attractor's section point negated and its fraction the same;
//! - inside its hysteresis band the two attractors are the upper and lower stable branches of
//!   a first-order harmonic balance derived here;
//! - the linear oscillator (γ = 0) has one attractor, the exact harmonic response, reached from
//!   every cell, its Floquet exponent −ζ;
//! - Ueda's chaotic oscillator never recurs: its cells stay unresolved, not merged;
//! - the cells do not depend on the thread count, nor on how the rows are split into shards;
//! - a coordinate the model does not have is refused by name.

use gearscope_core::model::ModelKind;
use gearscope_core::params::Params;
use gearscope_core::periodic::basins::{
    classify, run_basins, run_cells, shard_cells, BasinAxis, BasinError, BasinSpec, Basins,
    CellRun, UNRESOLVED_LABEL,
};

fn duffing(overrides: &[&str]) -> Params {
    let mut p = Params::preset("duffing").expect("the duffing preset");
    p.apply_overrides(overrides).expect("valid overrides");
    p
}

/// An n × n grid of x, dx over [−half, half]² at Ω.
fn grid(omega: f64, n: usize, half: f64) -> BasinSpec {
    BasinSpec::new(
        ModelKind::Duffing,
        omega,
        BasinAxis::new("x", -half, half, n),
        BasinAxis::new("dx", -half, half, n),
    )
}

fn run(p: &Params, spec: &BasinSpec) -> (CellRun, Basins) {
    run_basins(p, spec, &mut |_| {}).expect("the basins")
}

/// The amplitudes a of the first-order harmonic balance of x'' + 2ζx' + x + γx³ = F cos Ωt
/// (x = a cos(Ωt − φ)): s = a² solves s((1 − Ω² + ¾γs)² + (2ζΩ)²) = F², a cubic in s whose
/// roots are bracketed on a fine grid and bisected.
fn harmonic_balance(zeta: f64, gamma: f64, force: f64, omega: f64) -> Vec<f64> {
    let f = |s: f64| {
        let k = 1.0 - omega * omega + 0.75 * gamma * s;
        s * (k * k + (2.0 * zeta * omega).powi(2)) - force * force
    };
    let (n, top) = (100_000, 25.0);
    let mut roots = Vec::new();
    for i in 0..n {
        let (mut lo, mut hi) = (top * i as f64 / n as f64, top * (i + 1) as f64 / n as f64);
        if f(lo) * f(hi) > 0.0 {
            continue;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(lo) * f(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        roots.push((0.5 * (lo + hi)).sqrt());
    }
    roots
}

#[test]
fn duffing_basins_half_a_period_later_are_turned_through_180_degrees() {
    // The preset: ζ = 0.05, γ = 0.1, F = 0.3; Ω = 1.18 lies between its folds (1.152, 1.213).
    let p = duffing(&[]);
    let omega = 1.18;
    let n = 20;
    let mut spec = grid(omega, n, 3.0);
    let (_, at0) = run(&p, &spec);
    spec.phase = 0.5;
    let (_, at_half) = run(&p, &spec);
    for b in [&at0, &at_half] {
        assert_eq!(
            b.attractors.len(),
            2,
            "two coexisting motions: {:?}",
            b.attractors
        );
        assert_eq!(
            b.unresolved.cells + b.diverged.cells,
            0,
            "every cell recurs"
        );
        for a in &b.attractors {
            assert_eq!(a.period, 1, "period-1 motions");
            let o = a
                .orbit
                .as_ref()
                .expect("shooting finds the orbit through it");
            assert!(
                o.stable && o.lambda1_per_s < 0.0,
                "an attractor is stable: {o:?}"
            );
        }
    }
    // The stable branches of the balance are its largest and smallest amplitudes; first
    // order leaves out the third harmonic (γa³/(4(9Ω² − 1)) ≈ 0.03 on the upper branch), which
    // moves the first by well under 1 %: allow 2 %.
    let hb = harmonic_balance(0.05, 0.1, 0.3, omega);
    assert_eq!(
        hb.len(),
        3,
        "three balance solutions inside the band: {hb:?}"
    );
    let mut a1: Vec<f64> = at0.attractors.iter().map(|a| a.delta_a1).collect();
    a1.sort_by(f64::total_cmp);
    for (found, expected) in a1.iter().zip([hb[0], hb[2]]) {
        assert!(
            (found - expected).abs() <= 0.02 * expected,
            "first harmonic {found} against the balance's {expected}"
        );
    }
    // S maps the phase-0 section point P of an attractor onto the phase-½ point −P of its
    // image, and the cell (i, j) onto (n−1−i, n−1−j) (the grid values are exact negatives).
    let mut mismatched = 0;
    for a in &at0.attractors {
        let [x, v] = a.section_points[0];
        let image = at_half
            .attractors
            .iter()
            .find(|b| {
                let [bx, bv] = b.section_points[0];
                (bx + x).abs() < 1e-3 && (bv + v).abs() < 1e-3
            })
            .unwrap_or_else(|| panic!("no attractor at phase ½ through −({x}, {v})"));
        let cells_of = |b: &Basins, id: usize| b.labels.iter().filter(|&&l| l == id as i64).count();
        assert!(
            cells_of(&at0, a.id).abs_diff(cells_of(&at_half, image.id)) <= 2,
            "equal fractions: {} against {}",
            a.share.fraction,
            image.share.fraction
        );
        for j in 0..n {
            for i in 0..n {
                let here = at0.labels[j * n + i] == a.id as i64;
                let there = at_half.labels[(n - 1 - j) * n + (n - 1 - i)] == image.id as i64;
                mismatched += usize::from(here != there);
            }
        }
    }
    // Only a cell within rounding of a basin boundary could differ (the forcing's phase is
    // shifted in floating point, not exactly): allow two such cells, each counted for both
    // attractors.
    assert!(
        mismatched <= 4,
        "{mismatched} cell labels break the symmetry"
    );
}

#[test]
fn the_linear_oscillator_has_one_attractor_the_harmonic_response() {
    let p = duffing(&["duffing.gamma=0"]);
    let (zeta, force, omega) = (0.05, 0.3, 1.18);
    let (cells, b) = run(&p, &grid(omega, 8, 4.0));
    assert_eq!(cells.cells.len(), 64);
    assert_eq!(b.attractors.len(), 1, "{:?}", b.attractors);
    let a = &b.attractors[0];
    assert_eq!((a.period, a.share.cells), (1, 64));
    assert_eq!((a.share.fraction, a.share.fraction_se), (1.0, 0.0));
    // |X| = F / √((1 − Ω²)² + (2ζΩ)²); Newmark's period error (Ω dt)²/12 = 2e-4 at 128 steps a
    // period moves it by about 5 × that here (d ln|X| / d ln ω_n ≈ 4.6 at Ω = 1.18).
    let exact = force / ((1.0 - omega * omega).powi(2) + (2.0 * zeta * omega).powi(2)).sqrt();
    assert!(
        (a.delta_a1 - exact).abs() <= 5e-3 * exact,
        "amplitude {} against the exact {exact}",
        a.delta_a1
    );
    // The damped eigenvalues −ζ ± i√(1 − ζ²): Floquet exponents Re s = −ζ (the trapezoidal
    // map's error is O((|s| dt)²/12) ≈ 1e-4).
    let o = a.orbit.as_ref().expect("the orbit");
    assert!(
        (o.lambda1_per_s + zeta).abs() < 1e-3,
        "λ1 = {} against −ζ = {}",
        o.lambda1_per_s,
        -zeta
    );
}

#[test]
fn cells_that_never_recur_stay_unresolved() {
    // Ueda's chaotic oscillator x'' + 0.05x' + x³ = 7.5 cos t (Y. Ueda, "Randomly
    // transitional phenomena in the system governed by Duffing's equation", J. Stat. Phys.
    // 20, 181–196, 1979: the "Japanese attractor"); the linear term, which the set needs
    // positive, is negligible at 1e-9. Checked beforehand with an independent Newmark script:
    // none of a 6 × 6 grid over [−3, 3]² recurs within 100 periods.
    let p = duffing(&[
        "duffing.zeta=0.025",
        "duffing.alpha=1e-9",
        "duffing.gamma=1",
        "duffing.force=7.5",
    ]);
    let mut spec = grid(1.0, 6, 3.0);
    spec.max_periods = 100;
    spec.dt_max_s = Some(std::f64::consts::TAU / 512.0);
    let (_, b) = run(&p, &spec);
    let n = spec.cells();
    assert!(
        b.unresolved.cells * 10 >= 9 * n,
        "chaos does not recur: {} of {n} unresolved, attractors {:?}",
        b.unresolved.cells,
        b.attractors
    );
    let labelled = b.labels.iter().filter(|&&l| l == UNRESOLVED_LABEL).count();
    assert_eq!(
        labelled, b.unresolved.cells,
        "unresolved cells are labelled -1"
    );
    let members: usize = b.attractors.iter().map(|a| a.share.cells).sum();
    assert_eq!(members + b.unresolved.cells + b.diverged.cells, n);
    let f = b.unresolved.fraction;
    assert!((b.unresolved.fraction_se - (f * (1.0 - f) / n as f64).sqrt()).abs() < 1e-15);
}

#[test]
fn cells_do_not_depend_on_threads_or_shards() {
    let p = duffing(&[]);
    let spec = grid(1.18, 8, 3.0);
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool")
            .install(|| run(&p, &spec).0.cells)
    };
    let one = on(1);
    assert_eq!(one, on(3), "one thread against three");
    // Two shards of rows, joined, classify as the whole grid does.
    let mut joined = Vec::new();
    for k in 0..2 {
        let cells = shard_cells(&spec, k, 2);
        assert_eq!(cells.len(), 32);
        joined.extend(
            run_cells(&p, &spec, &cells, &mut |_| {})
                .expect("a shard")
                .cells,
        );
    }
    assert_eq!(joined, one, "shards against the whole grid");
    let (whole, shards) = (
        classify(&p, &spec, &one).expect("classified"),
        classify(&p, &spec, &joined).expect("classified"),
    );
    assert_eq!(whole.labels, shards.labels);
}

#[test]
fn a_coordinate_the_model_does_not_have_is_refused_by_name() {
    let p = duffing(&[]);
    let mut spec = grid(1.18, 4, 1.0);
    spec.y.coordinate = "theta2".into();
    let e = run_basins(&p, &spec, &mut |_| {}).expect_err("theta2 is not the oscillator's");
    assert!(matches!(e, BasinError::Coordinate { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("`theta2`") && text.contains("allowed x, dx"),
        "{text}"
    );

    let gears = Params::default_set();
    let two_dof = BasinSpec::new(
        ModelKind::Torsional,
        1000.0,
        BasinAxis::new("y1", -1e-6, 1e-6, 4),
        BasinAxis::new("dtheta1", -1.0, 1.0, 4),
    );
    let text = run_basins(&gears, &two_dof, &mut |_| {})
        .expect_err("the 2-DOF model has no y1")
        .to_string();
    assert!(
        text.contains("`y1`") && text.contains("theta1, theta2, dtheta1, dtheta2"),
        "{text}"
    );

    spec.y.coordinate = "x".into();
    let text = run_basins(&p, &spec, &mut |_| {})
        .expect_err("one coordinate twice")
        .to_string();
    assert!(
        text.contains("--y") && text.contains("other than --x"),
        "{text}"
    );
}
