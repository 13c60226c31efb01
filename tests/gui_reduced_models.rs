//! The window on the reduced models (`--preset ks1990`, `[sdof]`, `[duffing]`), without a
//! display: the live run steps the oscillator and agrees with the finished case, its λ has
//! both exponents with the sum the damping fixes, the window state takes the set's own
//! sliders (Ω, Fₐ, ζ or Ω, F, γ), speed and step and remembers only the gear pair's, and the
//! views speak the model's units.
//!
//! References: Kahraman and Singh's single-DOF gear pair (J. Sound Vib. 142(1), 1990) with the
//! preset's ζ = 0.05, F_m = F_a = 0.1, x'' + 2ζx' + f(x) = F_m + F_a Ω² cos Ωτ; the one-term
//! harmonic balance of `crates/gearscope-core/tests/common/reference.rs` (code that shares
//! nothing with the simulator); the divergence of the flow, −2ζ (closed form).
#[path = "../crates/gearscope-core/tests/common/reference.rs"]
mod reference;

use gearscope::app::scenes;
use gearscope::app::state::*;
use gearscope_core::analysis::Impact;
use gearscope_core::live::LiveRun;
use gearscope_core::model::ModelKind;
use gearscope_core::params::{Params, ReducedModel};
use gearscope_core::sim::{run_case, CaseSpec};
use gearscope_core::solver::{IntegratorSettings, Method};
use gearscope_render::scene::PanelKind;
use std::path::PathBuf;

/// The preset's damping ratio, mean and alternating force (assets/presets/ks1990.toml).
const ZETA: f64 = 0.05;
const F_MEAN: f64 = 0.1;
const F_ALT: f64 = 0.1;
/// On the upper branch of the frequency response: single-sided impacts, reached from rest.
const OMEGA: f64 = 0.8;

fn ks1990() -> Params {
    let p = Params::preset("ks1990").expect("the ks1990 preset is valid");
    match p.reduced {
        Some(ReducedModel::Sdof(s)) => {
            assert_eq!((s.zeta, s.f_mean, s.f_alt), (ZETA, F_MEAN, F_ALT))
        }
        other => panic!("ks1990 is not an sdof set: {other:?}"),
    }
    p
}

fn sdof_newmark(omega: f64) -> IntegratorSettings {
    IntegratorSettings {
        method: Method::Newmark,
        dt: ModelKind::Sdof.default_dt(omega),
        rtol: 1e-9,
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "gearscope-gui-reduced-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A live run of ks1990 at Ω = 0.8 stepped (λ on) until it is steady and λ has been measured
/// over 40 forcing periods.
fn steady_live_run() -> (LiveRun, gearscope_core::live::Snapshot) {
    let mut run = LiveRun::new(ks1990(), OMEGA, sdof_newmark(OMEGA), 0);
    run.set_lyapunov(true);
    for _ in 0..400 {
        run.advance(1000);
        let s = run.snapshot();
        assert!(s.diverged.is_none(), "{:?}", s.diverged);
        let measured = s
            .lyapunov
            .as_ref()
            .is_some_and(|l| l.measured_s >= 40.0 * s.common_period_s);
        if s.steady && measured {
            return (run, s);
        }
    }
    panic!("not steady with λ measured within 400 000 steps");
}

/// The live run steps the oscillator itself: its steady x range is the finished case's, both
/// from rest on the same time grid (the same Newmark kernel at the model's default step, the
/// same analysis samples, about 16 a forcing period). Both windows start past the live
/// settling time (40 forcing periods, 314 τ at Ω = 0.8), where e^(−ζτ) ≈ 1.5e-7 of the
/// transient is left, so the two ranges agree to 1e-6; samples half a sample interval
/// (≈ 0.25 τ) off the case's would move x_min by several 1e-3.
#[test]
fn live_run_of_ks1990_agrees_with_the_finished_case() {
    let (_, s) = steady_live_run();
    let stats = s.stats.expect("steady");
    assert_eq!(s.impact, Some(Impact::Single), "{stats:?}");
    // Single-sided impacts: the teeth part (x below 1) and never reach the back flank (−1).
    assert!(
        (-1.0..1.0).contains(&stats.delta_min) && stats.delta_max > 1.0,
        "{stats:?}"
    );
    // Units: Ω is the forcing frequency in units of ω_n, the period 2π/Ω in τ.
    assert!((s.common_period_s - std::f64::consts::TAU / OMEGA).abs() < 1e-12);

    let mut spec = CaseSpec::new(
        OMEGA,
        100.0 * s.common_period_s,
        Method::Newmark,
        sdof_newmark(OMEGA).dt,
    );
    spec.model = ModelKind::Sdof;
    let case = run_case(&ks1990(), &spec, &mut |_, _| {}).expect("a valid sdof case");
    assert!(case.diverged.is_none());
    assert_eq!(case.grid.dt, s.integrator.dt, "the same time grid");
    let x = case
        .summary(1)
        .oscillator
        .expect("an sdof summary reports x");
    for (live, finished, name) in [
        (stats.delta_min, x.x_min, "x_min"),
        (stats.delta_max, x.x_max, "x_max"),
    ] {
        assert!(
            (live - finished).abs() < 1e-6,
            "{name}: live {live} vs case {finished}"
        );
    }

    // The first harmonic against the independent one-term harmonic balance of the upper
    // branch, which is 1–3 % low over Ω = 0.8–1.2 (it leaves out the harmonics, 2Ω carries a
    // tenth of Ω's amplitude here): 6 % holds it, the linear lower branch (X ≈ 0.17) not.
    let hb =
        reference::ks_harmonic_balance_all(ZETA, F_MEAN, F_ALT * OMEGA * OMEGA, OMEGA, 1.0, 2000);
    let (_, hb_amplitude) = *hb.last().expect("a harmonic-balance solution");
    let sp = s.spectrum.as_ref().expect("steady spectrum");
    let x_a1 = sp.amplitude_at(s.f_m);
    assert!(
        (x_a1 - hb_amplitude).abs() < 0.06 * hb_amplitude,
        "x_a1 {x_a1} vs harmonic balance {hb_amplitude}"
    );
}

/// The live λ of the oscillator: two exponents (x, x'), summing to the divergence of the flow,
/// −2ζ (the dead zone acts on x only). With both measured the sum is log|det| of the Newmark
/// step maps, whose rate is −2ζ/(1 + k dt²/4) in contact (k = 1) and −2ζ apart: at the
/// default step 2π/128 at most 6e-4 relative, so 1e-3 of 2ζ holds it. The
/// orbit is a stable period-1 orbit: λ1 < 0.
#[test]
fn live_lyapunov_of_ks1990_has_both_exponents_and_their_sum_is_minus_two_zeta() {
    let (_, s) = steady_live_run();
    let l = s.lyapunov.expect("measured");
    assert_eq!(l.exponents_per_s.len(), 2, "{:?}", l.exponents_per_s);
    assert_eq!(l.exponents_per_s[0], l.lle_per_s);
    let sum: f64 = l.exponents_per_s.iter().sum();
    assert!(
        (sum + 2.0 * ZETA).abs() <= 1e-3 * 2.0 * ZETA,
        "sum {sum} vs {}",
        -2.0 * ZETA
    );
    assert!(
        l.lle_per_s < 0.0,
        "λ1 = {} ± {}",
        l.lle_per_s,
        l.uncertainty_per_s
    );
}

/// The window state of a reduced set: its own sliders, Ω = 1 and the model's step, `omega=`
/// and its keys (or their short names) change what the live run gets, a gear pair's key is
/// refused; the gear pair's state still has ω, b, eᵣ and comes back as it was.
#[test]
fn window_state_of_ks1990_has_its_own_sliders_and_remembers_the_gear_pair() {
    let symbols = |s: &AppState| sliders(&s.params).map(|q| q.symbol);
    let keys = |s: &AppState| sliders(&s.params).map(|q| q.key);
    let mut s = AppState::default();
    assert_eq!(keys(&s), ["omega", "mesh.b", "mesh.er"]);
    assert_eq!(sliders(&s.params), SLIDERS);
    s.apply_assignment("omega=3000").unwrap();
    let gear = s.clone();
    // A gear pair's state is remembered as it is.
    assert_eq!(gear.remembered(), gear);

    s.use_params(ks1990());
    assert_eq!(keys(&s), ["omega", "sdof.f_alt", "sdof.zeta"]);
    assert_eq!(symbols(&s), ["Ω", "Fₐ", "ζ"]);
    // The remembered ω (3000 rad/s) is the gear pair's, not Ω; the step is the model's at
    // the top of the Ω slider, so it holds over the slider and an Ω sweep.
    assert_eq!(s.omega, 1.0);
    let top = sliders(&s.params)[0].span.expect("a slider").max;
    assert_eq!(s.dt_s, ModelKind::Sdof.default_dt(top));
    assert!(s.dt_s <= ModelKind::Sdof.default_dt(1.0));
    assert!(!s.visible_views().contains(&ViewKind::Gears));

    s.apply_assignment("omega=0.9").unwrap();
    s.apply_assignment("sdof.f_alt=0.2").unwrap();
    assert_eq!(s.omega, 0.9);
    match s.params.reduced {
        Some(ReducedModel::Sdof(x)) => assert_eq!((x.f_alt, x.zeta), (0.2, ZETA)),
        other => panic!("{other:?}"),
    }
    // The transmission-error forcing: e = F_a cos Ωτ, the equivalent pair's eᵣ.
    assert_eq!(s.params.mesh.er, 0.2);
    // Short names; ζ sets the equivalent mesh damping 2ζ.
    s.apply_assignment("zeta=0.1").unwrap();
    assert!((s.params.mesh.cm - 0.2).abs() < 1e-15);
    s.apply_assignment("f_alt=0.15").unwrap();
    assert_eq!(s.params.mesh.er, 0.15);
    for bad in ["omega=2000", "mesh.b=3e-5", "b=3e-5", "duffing.force=0.2"] {
        assert!(s.apply_assignment(bad).is_err(), "{bad}");
    }
    assert!(s.set_dt(1.0).is_err());
    s.set_dt(0.01).unwrap();

    // The live run takes the new set and Ω, continuing.
    let mut run = LiveRun::new(ks1990(), 1.0, sdof_newmark(1.0), 0);
    run.advance(500);
    run.set_params(s.params.clone(), s.omega, 1);
    run.advance(10);
    let snap = run.snapshot();
    assert_eq!((snap.generation, snap.omega), (1, 0.9));
    assert_eq!(snap.params.mesh.er, 0.15);
    assert!(snap.diverged.is_none());

    // The sweep sweeps the sliders' quantities, Ω over its range by default, as the model.
    assert_eq!(s.sweep.param.symbol, "Ω");
    s.check_sweep().unwrap();
    let spec = s.sweep_spec();
    assert_eq!(spec.model, ModelKind::Sdof);
    assert_eq!(spec.periods, ModelKind::Sdof.default_periods());
    for a in ["sweep.param=sdof.f_alt", "sweep.from=0", "sweep.to=0.3"] {
        s.apply_assignment(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s.check_sweep().unwrap();
    assert!(s.apply_assignment("sweep.param=mesh.b").is_err());

    // Only the gear pair is remembered, and it comes back as it was.
    let d = temp_dir("remembered");
    let path = d.join("window-state.json");
    save_state(&path, &s.remembered()).unwrap();
    let (back, msg) = load_state(&path);
    assert_eq!(msg, None);
    assert_eq!(
        (back.params.clone(), back.omega, back.dt_s),
        (gear.params.clone(), 3000.0, gear.dt_s)
    );
    assert_eq!(back.sweep, gear.sweep);
    s.use_params(Params::default_set());
    assert_eq!((s.omega, s.dt_s), (3000.0, gear.dt_s));
    assert_eq!(keys(&s), ["omega", "mesh.b", "mesh.er"]);
    assert_eq!(s.sweep, gear.sweep);
}

/// The Duffing oscillator's sliders are Ω, F, γ, with their short names.
#[test]
fn window_state_of_the_duffing_oscillator_has_omega_force_gamma() {
    let mut s = AppState::default();
    s.use_params(Params::preset("duffing").expect("the duffing preset is valid"));
    assert_eq!(
        sliders(&s.params).map(|q| q.key),
        ["omega", "duffing.force", "duffing.gamma"]
    );
    s.apply_assignment("force=0.4").unwrap();
    s.apply_assignment("gamma=0.2").unwrap();
    match s.params.reduced {
        Some(ReducedModel::Duffing(d)) => assert_eq!((d.force, d.gamma), (0.4, 0.2)),
        other => panic!("{other:?}"),
    }
    assert!(s.apply_assignment("sdof.f_alt=0.1").is_err());
    // A reduced set after another: a sweep of F (no slider of sdof's) becomes the Ω sweep.
    s.apply_assignment("sweep.param=duffing.force").unwrap();
    s.use_params(ks1990());
    assert_eq!(s.sweep.param.key, "omega");
    assert!(sliders(&s.params).contains(&s.sweep.param));
    s.check_sweep().unwrap();
}

/// The views of a reduced model in its units: x = δ/b over τ with the ±1 band, one phase
/// plane (x, dx/dτ), frequencies per unit τ, no metres, seconds or hertz.
#[test]
fn views_of_ks1990_speak_its_units() {
    let (_, s) = steady_live_run();
    let plot_of = |scene: &gearscope_render::scene::Scene, i: usize| match &scene.panels[i].kind {
        PanelKind::Plot(p) => p.clone(),
        _ => panic!("a plot"),
    };
    let si = |text: &str| text.contains("[m]") || text.contains("Hz") || text.contains("[s]");

    let delta = scenes::delta_scene(&s);
    let x = plot_of(&delta, 0);
    assert!(delta.title.starts_with("x(t)"), "{}", delta.title);
    assert_eq!(x.y_label, "x = δ/b");
    assert!(x.x_label.contains('τ'), "{}", x.x_label);
    // The band is ±b with b = 1.
    assert_eq!((x.bands[0].y0, x.bands[0].y1), (-1.0, 1.0));
    assert!(x.legend[0].0.contains("±1"), "{:?}", x.legend);

    let phase = scenes::phase_scene(&s, 1.6);
    assert_eq!(phase.panels.len(), 1, "x alone: y₁ is held");
    let pp = plot_of(&phase, 0);
    assert_eq!(
        (pp.x_label.as_str(), pp.y_label.as_str()),
        ("x = δ/b", "dx/dτ")
    );

    let spectrum = plot_of(&scenes::spectrum_scene(&s), 0);
    assert!(spectrum.x_label.contains("1/τ"), "{}", spectrum.x_label);
    // f_r = f_m for the one-tooth pinion: only the forcing frequency's marks.
    assert!(spectrum.markers.iter().all(|m| m.label != "fᵣ"));

    let waterfall = scenes::waterfall_scene(&s.waterfall, scenes::default_waterfall_camera());
    match &waterfall.panels[0].kind {
        PanelKind::Waterfall(w) => assert!(w.x_label.contains("1/τ") && !si(&w.y_label)),
        _ => panic!("a waterfall"),
    }
    for p in [&x, &pp, &spectrum] {
        assert!(
            !si(&p.x_label) && !si(&p.y_label),
            "{} / {}",
            p.x_label,
            p.y_label
        );
    }
    assert!(
        !si(&delta.note) && delta.note.contains("Ω = 0.8"),
        "{}",
        delta.note
    );
}
