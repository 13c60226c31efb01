//! The app's state logic without a window: sliders ↔ parameters, validation, scripts, export
//! paths, the remembered window state, and the live simulation stepped synchronously.

use gearscope::app::script::{check_script, parse_script, ScriptCommand};
use gearscope::app::state::*;
use gearscope_core::live::LiveRun;
use gearscope_core::params::Params;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gearscope-gui-state-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn slider_positions_map_both_ways_and_b_is_logarithmic() {
    for key in SliderKey::ALL {
        let s = key.spec();
        assert_eq!(s.from_position(0.0), s.min);
        assert_eq!(s.from_position(1.0), s.max);
        for u in [0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
            let v = s.from_position(u);
            assert!((s.to_position(v) - u).abs() < 1e-12, "{key:?} u = {u}");
        }
        // Out of range and non-finite positions clamp instead of producing garbage.
        assert_eq!(s.from_position(-3.0), s.min);
        assert_eq!(s.from_position(f64::NAN), s.min);
        assert_eq!(s.to_position(1e9), 1.0);
    }
    let b = SliderKey::Backlash.spec();
    assert!(b.log);
    // Half-way on a log slider is the geometric mean.
    let mid = b.from_position(0.5);
    assert!((mid - (b.min * b.max).sqrt()).abs() < 1e-18);
    assert_eq!(
        (SliderKey::Omega.spec().min, SliderKey::Omega.spec().max),
        (200.0, 6000.0)
    );
    assert_eq!(SliderKey::ErrorAmplitude.spec().max, 6e-5);
}

#[test]
fn slider_changes_go_through_parameter_validation() {
    let mut s = AppState::default();
    s.set_slider(SliderKey::Backlash, 3e-5).unwrap();
    assert_eq!(s.params.mesh.b, 3e-5);
    s.set_slider_position(SliderKey::Omega, 1.0).unwrap();
    assert_eq!(s.omega, 6000.0);
    s.set_slider(SliderKey::ErrorAmplitude, 0.0).unwrap();
    assert_eq!(s.params.mesh.er, 0.0);

    // Out of the slider range: an error naming the range, nothing changes.
    let before = s.clone();
    let e = s
        .set_slider(SliderKey::Omega, 10.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("ω") && e.contains("6e3"), "{e}");
    assert!(s.set_slider(SliderKey::Backlash, f64::NAN).is_err());
    assert!(s.set_slider(SliderKey::ErrorAmplitude, -1e-6).is_err());
    assert_eq!(s, before);

    // Other keys: typed text, validated by Params (range and consistency).
    s.set_param_text("mesh.cm", "400").unwrap();
    assert_eq!(s.params.mesh.cm, 400.0);
    assert!(s.set_param_text("mesh.km", "-1").is_err());
    assert!(
        s.set_param_text("gear.rb1", "0.5").is_err(),
        "rb1 z2 = rb2 z1 is checked"
    );
    assert!(s.set_param_text("mesh.nope", "1").is_err());
    s.set_param_text("options.gravity_at_mass_center", "true")
        .unwrap();
    assert!(s.params.options.gravity_at_mass_center);
    assert_eq!(s.params.mesh.cm, 400.0);

    assert!(parse_number(" 2.5e-5 ").is_ok());
    assert!(parse_number("abc").is_err());
    assert!(parse_number("inf").is_err());
    assert!(s.set_dt(1.0).is_err());
    assert!(s.set_time_dilation(0.5).is_err());
    s.set_exaggeration(10.0).unwrap();
}

#[test]
fn scripts_and_assignments() {
    let step = parse_script("frame=30:mesh.b=3e-5").unwrap();
    assert_eq!(step.frame, 30);
    assert_eq!(
        step.commands,
        vec![ScriptCommand::Assign("mesh.b=3e-5".to_string())]
    );
    let step = parse_script("frame=5:omega=3000, mesh.er=1e-5,sweep=start,export=window").unwrap();
    assert_eq!(
        step.commands[1..],
        [
            ScriptCommand::Assign("mesh.er=1e-5".to_string()),
            ScriptCommand::StartSweep,
            ScriptCommand::Export(ExportRequest::Window)
        ]
    );
    for bad in [
        "mesh.b=3e-5",
        "frame=x:mesh.b=1",
        "frame=3:",
        "frame=3:mesh.b",
        "frame=3:sim=stop",
        "frame=3:sweep=begin",
    ] {
        assert!(parse_script(bad).is_err(), "{bad}");
    }
    let mut s = AppState::default();
    s.apply_assignment("omega=3000").unwrap();
    s.apply_assignment("mesh.b=3e-5").unwrap();
    assert_eq!((s.omega, s.params.mesh.b), (3000.0, 3e-5));
    assert!(s.apply_assignment("omega=1e9").is_err());
    assert!(s.apply_assignment("no equals sign").is_err());
}

#[test]
fn presets_are_valid_settings() {
    let ps = presets();
    assert!(ps.len() >= 10);
    for p in &ps {
        let mut s = AppState::default();
        s.apply_preset(p)
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        s.sweep.validate().unwrap();
    }
}

#[test]
fn export_paths_never_overwrite() {
    let d = temp_dir("paths");
    // Each name is reserved (created) when chosen, so the next choice is the next name.
    let first = fresh_path(&d, "gears", "png").unwrap();
    assert_eq!(first, d.join("gears.png"));
    assert!(first.exists());
    let second = fresh_path(&d, "gears", "png").unwrap();
    assert_eq!(second, d.join("gears-1.png"));
    assert_eq!(
        fresh_path(&d, "gears", "png").unwrap(),
        d.join("gears-2.png")
    );

    // A PNG + CSV set gets one number that is free for both files.
    std::fs::write(d.join("waterfall.csv"), b"x").unwrap();
    let set = fresh_export_set(&d, "waterfall", &["png", "csv"]).unwrap();
    assert_eq!(
        set,
        vec![d.join("waterfall-1.png"), d.join("waterfall-1.csv")]
    );

    // Saving a parameter file refuses to replace one unless confirmed.
    let p = d.join("params.toml");
    save_params(&p, &Params::default_set(), false).unwrap();
    let e = save_params(&p, &Params::default_set(), false).unwrap_err();
    assert!(
        matches!(e, gearscope_core::files::FileError::Exists { .. }),
        "{e}"
    );
    save_params(&p, &Params::default_set(), true).unwrap();
    assert_eq!(Params::from_file(&p).unwrap(), Params::default_set());
}

#[test]
fn window_state_is_remembered_and_bad_files_are_tolerated() {
    let d = temp_dir("persist");
    assert_eq!(
        state_file_path_from(Some(d.clone()), Some("/home/x".into())),
        Some(d.join("gearscope/window-state.json"))
    );
    assert_eq!(
        state_file_path_from(None, Some("/home/x".into())),
        Some(PathBuf::from("/home/x/.config/gearscope/window-state.json"))
    );
    // A relative XDG_CONFIG_HOME is invalid by the spec: fall back to HOME.
    assert_eq!(
        state_file_path_from(Some("rel".into()), Some("/h".into())),
        Some(PathBuf::from("/h/.config/gearscope/window-state.json"))
    );
    assert_eq!(state_file_path_from(None, None), None);

    let path = d.join("gearscope/window-state.json");
    let (s, msg) = load_state(&path);
    assert_eq!(
        (s, msg),
        (AppState::default(), None),
        "missing file: defaults, quietly"
    );

    let mut s = AppState {
        omega: 3333.0,
        ..AppState::default()
    };
    s.params.mesh.b = 4e-5;
    s.layout.row_split = 0.3;
    s.views[ViewKind::Waterfall.index()] = false;
    s.last_params_file = Some("my.toml".into());
    save_state(&path, &s).unwrap();
    let (back, msg) = load_state(&path);
    assert_eq!(msg, None);
    assert_eq!(back, s);

    std::fs::write(&path, "{ not json").unwrap();
    let (back, msg) = load_state(&path);
    assert_eq!(back, AppState::default());
    assert!(msg.unwrap().contains("not a valid"));

    // Partly valid: missing fields take defaults, out-of-range ones are repaired.
    std::fs::write(
        &path,
        r#"{"omega": -5, "time_dilation": 80, "layout": {"row_split": 7}}"#,
    )
    .unwrap();
    let (back, msg) = load_state(&path);
    assert_eq!(back.omega, AppState::default().omega);
    assert_eq!(back.time_dilation, 80.0);
    assert_eq!(back.layout.row_split, 0.5);
    assert!(msg.is_some());
}

#[test]
fn layout_separators_stay_in_bounds() {
    let mut l = Layout::default();
    l.drag_separator(ViewKind::Gears, ViewKind::Delta, 0.25);
    let (a, b) = (l.weights[0], l.weights[1]);
    assert!((a + b - 2.0).abs() < 1e-6 && a > b);
    l.drag_separator(ViewKind::Gears, ViewKind::Delta, 10.0);
    assert!(l.weights[1] / (l.weights[0] + l.weights[1]) >= Layout::MIN_WEIGHT - 1e-6);
    l.set_row_split(2.0);
    assert_eq!(l.row_split, 0.85);
    let (top, bottom) = Layout::rows(&ViewKind::ALL);
    assert_eq!((top.len(), bottom.len()), (3, 3));
    let (top, bottom) = Layout::rows(&[ViewKind::Gears]);
    assert_eq!((top.len(), bottom.len()), (1, 0));
}

#[test]
fn live_run_continues_from_its_state_and_reports_steady_analysis() {
    let p = Params::default_set();
    let mut run = LiveRun::new(p.clone(), 2000.0, AppState::default().integrator(), 0);
    // 0.1 s: past the settling time and one analysis window.
    run.advance(400_000);
    let s = run.snapshot();
    assert!(s.diverged.is_none());
    assert!(
        s.steady,
        "t = {} s, settle {} s",
        s.t_since_change_s, s.settle_s
    );
    assert!(s.spectrum.is_some() && s.impact.is_some());
    assert!(s.poincare.len() >= 8);
    assert!(!s.waterfall.is_empty());
    let last = *s.trace.last().unwrap();

    // A change continues from (q, v) with the time origin moved: no jump, analysis restarts.
    let mut p2 = p.clone();
    p2.mesh.b = 3e-5;
    run.set_params(p2, 2500.0, 1);
    run.advance(64);
    let s2 = run.snapshot();
    assert_eq!(s2.generation, 1);
    assert!(!s2.steady);
    let first = s2.trace[0];
    assert!(first.t < 2e-5, "time origin at the change: t = {}", first.t);
    // Within a few steps of the switch the state is where the old run left it.
    let scale_y = s.trace.iter().map(|x| x.q[0].abs()).fold(0.0, f64::max);
    assert!(
        (first.q[0] - last.q[0]).abs() < 0.5 * scale_y,
        "{} vs {}",
        first.q[0],
        last.q[0]
    );
    assert!((first.q[1] - last.q[1]).abs() < 1e-3);

    // Restart from rest.
    run.restart(2);
    let s3 = run.snapshot();
    assert!(s3.trace.is_empty() && s3.generation == 2);
}

#[test]
fn export_csv_has_headers_and_rows() {
    let mut run = LiveRun::new(
        Params::default_set(),
        3000.0,
        AppState::default().integrator(),
        0,
    );
    run.advance(300_000);
    let s = run.snapshot();
    let t = gearscope::app::export::trajectory_csv(&s);
    assert!(t.contains("t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta,Fm"));
    assert!(t.lines().count() > s.trace.len());
    let sp = gearscope::app::export::spectrum_csv(&s);
    assert!(sp.lines().count() > 10, "steady spectrum exported");
    let w = gearscope::app::export::waterfall_csv(&s.waterfall);
    assert!(w.starts_with("row,omega,b,er,frequency_hz,amplitude_m"));
}

#[test]
fn scripts_are_checked_whole_before_they_run() {
    let s = AppState::default();
    let good = [
        parse_script("frame=10:omega=3000,sim=pause").unwrap(),
        parse_script("frame=20:mesh.b=3e-5,sweep=start,sim=play").unwrap(),
    ];
    check_script(&s, &good).unwrap();
    for (text, needle) in [
        ("frame=20:mesh.e_r=3e-5", "mesh.e_r"),
        ("frame=20:omega=1e6", "omega"),
        ("frame=20:mesh.b=-1", "mesh.b"),
    ] {
        let steps = [good[0].clone(), parse_script(text).unwrap()];
        let err = check_script(&s, &steps).expect_err(text).to_string();
        assert!(
            err.contains(needle) && err.contains("frame=20"),
            "{text}: {err}"
        );
    }
}

/// The live run under each integrator: the same steady motion (impact class, δ extremes) at
/// ω = 6000 rad/s, where the three integrators of `integrate` agree (tests/convergence.rs);
/// and a switch of integrator continues from the current state.
#[test]
fn live_run_under_each_integrator_and_switching_between_them() {
    use gearscope_core::solver::Method;
    let p = Params::default_set();
    let mut results = Vec::new();
    for method in [Method::Newmark, Method::Rk4, Method::Adaptive] {
        let st = AppState {
            method,
            ..AppState::default()
        };
        let mut run = LiveRun::new(p.clone(), 6000.0, st.integrator(), 0);
        assert_eq!(run.integrator().method, method);
        // 0.06 s, in uneven chunks as the thread takes them.
        for n in [1u64, 7, 255, 4096].iter().cycle().take(200) {
            run.advance(*n);
        }
        for _ in 0..50 {
            if run.snapshot().stats.is_some() {
                break;
            }
            run.advance(20_000);
        }
        let s = run.snapshot();
        assert!(s.diverged.is_none(), "{method}: {:?}", s.diverged);
        let stats = s.stats.expect("steady within 0.3 s");
        results.push((method, s.impact.unwrap(), stats.delta_min, stats.delta_max));
    }
    let (_, impact0, lo0, hi0) = results[0];
    let spread = hi0 - lo0;
    for &(m, impact, lo, hi) in &results {
        assert_eq!(impact, impact0, "{m}");
        // The three runs agree to ~2e-5 of the spread over whole runs; 1e-3 leaves room
        // for the live window starting at a different sample.
        assert!(
            (lo - lo0).abs() < 1e-3 * spread && (hi - hi0).abs() < 1e-3 * spread,
            "{m}: [{lo:e}, {hi:e}] vs [{lo0:e}, {hi0:e}]"
        );
    }

    // Switching integrator keeps (q, v): the first sample after the switch is within one
    // sample interval's motion of the last one before.
    let mut st = AppState::default();
    let mut run = LiveRun::new(p.clone(), 2000.0, st.integrator(), 0);
    run.advance(100_000);
    let before = *run.snapshot().trace.last().unwrap();
    st.method = Method::Adaptive;
    run.set_integrator(st.integrator(), 1);
    run.advance(200);
    let s = run.snapshot();
    assert_eq!(
        (s.generation, run.integrator().method),
        (1, Method::Adaptive)
    );
    let after = s.trace[0];
    // `after.t` counts from the switch; `before` was at most one sample interval before it.
    let elapsed = after.t + s.sample_interval_s;
    let max_speed = s
        .trace
        .iter()
        .map(|x| x.v[0].abs())
        .fold(before.v[0].abs(), f64::max);
    assert!(
        (after.q[0] - before.q[0]).abs() <= 2.0 * max_speed * elapsed,
        "y1 jumped from {:e} to {:e}",
        before.q[0],
        after.q[0]
    );
}

#[test]
fn integrator_settings_are_validated() {
    let mut s = AppState::default();
    s.apply_assignment("method=rk4").unwrap();
    s.apply_assignment("dt=1e-7").unwrap();
    s.apply_assignment("rtol=1e-10").unwrap();
    let i = s.integrator();
    assert_eq!(
        (i.method, i.dt, i.rtol),
        (gearscope_core::solver::Method::Rk4, 1e-7, 1e-10)
    );
    for (bad, needle) in [
        ("method=euler", "method"),
        ("dt=1", "dt"),
        ("rtol=0.1", "rtol"),
    ] {
        let e = s.apply_assignment(bad).expect_err(bad).to_string();
        assert!(e.contains(needle), "{bad}: {e}");
    }
}

/// Poincaré points lie at φ1 = ω1 t + phase1 = 2πm: from rest (phase1 = 0) and after a speed
/// change, where the forcing phases are carried over (phase1 = ω_old · t_switch).
#[test]
fn live_poincare_points_fall_on_whole_revolutions_of_the_driving_gear() {
    use std::f64::consts::TAU;
    let p = Params::default_set();
    let (w_old, w_new) = (2000.0, 2500.0);
    let mut run = LiveRun::new(p.clone(), w_old, AppState::default().integrator(), 0);
    // An odd number of steps, so the switch falls between samples and revolutions.
    let n_old = 200_003u64;
    run.advance(n_old);
    let s = run.snapshot();
    assert!(s.poincare.len() >= 8);
    // Rounded to the nearest step: within half a step of the exact crossing.
    let per_rev = s.integrator.dt * w_old / TAU;
    for x in &s.poincare {
        let revs = x.t * w_old / TAU;
        assert!(
            (revs - revs.round()).abs() <= 0.5 * per_rev + 1e-9,
            "t = {} s is {} revolutions",
            x.t,
            revs
        );
    }
    let t_switch = n_old as f64 * s.integrator.dt;
    run.set_params(p, w_new, 1);
    run.advance(200_001);
    let s2 = run.snapshot();
    assert!(s2.poincare.len() >= 8);
    let per_rev_new = s2.integrator.dt * w_new / TAU;
    for x in &s2.poincare {
        let revs = (w_old * t_switch + w_new * x.t) / TAU;
        assert!(
            (revs - revs.round()).abs() <= 0.5 * per_rev_new + 1e-9,
            "after the change: t = {} s is {} revolutions",
            x.t,
            revs
        );
    }
}

#[test]
fn a_remembered_tolerance_out_of_range_is_repaired() {
    let dir = std::env::temp_dir().join(format!("gearscope-rtol-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.json");
    let s = AppState {
        rtol: 0.5,
        ..AppState::default()
    };
    std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
    let (loaded, msg) = load_state(&path);
    assert_eq!(loaded.rtol, AppState::default().rtol);
    assert!(msg.is_some_and(|m| m.contains("rtol")));
}

#[test]
fn export_script_targets_and_sizes_are_validated() {
    assert_eq!(
        ExportRequest::parse("window").unwrap(),
        ExportRequest::Window
    );
    assert_eq!(
        ExportRequest::parse("view:phase").unwrap(),
        ExportRequest::View(ViewKind::Phase)
    );
    assert_eq!(
        ExportRequest::parse(" waterfall ").unwrap(),
        ExportRequest::WaterfallPngCsv
    );
    for bad in ["view:nothing", "png", "view:"] {
        let e = ExportRequest::parse(bad).expect_err(bad).to_string();
        assert!(
            e.contains("export") && e.contains("view:NAME"),
            "{bad}: {e}"
        );
    }
    let mut s = AppState::default();
    s.apply_assignment("export.width=640").unwrap();
    s.apply_assignment("export.dir=/tmp/x").unwrap();
    assert_eq!(
        (s.export.width_px, s.export.dir.clone()),
        (640, "/tmp/x".into())
    );
    for (bad, value) in [
        ("export.width=10", "10"),
        ("export.height=1e6", "1000000"),
        ("export.width=640.5", "640.5"),
    ] {
        let e = s.apply_assignment(bad).expect_err(bad).to_string();
        assert!(
            (e.contains("width") || e.contains("height")) && e.contains(value),
            "{bad}: {e}"
        );
    }
    assert!(s.apply_assignment("export.dir=").is_err());
    assert_eq!(s.export.width_px, 640, "a refused size leaves the setting");
    // A bad export target is refused when the script is parsed, naming its frame.
    let e = parse_script("frame=3:export=view:phasee")
        .expect_err("bad target")
        .to_string();
    assert!(e.contains("frame=3") && e.contains("phasee"), "{e}");
}

#[test]
fn sweep_settings_from_a_script() {
    let mut s = AppState::default();
    for a in [
        "sweep.param=mesh.b",
        "sweep.from=2e-5",
        "sweep.to=1e-4",
        "sweep.points=30",
        "sweep.down=true",
        "sweep.continue=true",
    ] {
        s.apply_assignment(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    let sw = &s.sweep;
    assert_eq!(
        (
            sw.param,
            sw.from,
            sw.to,
            sw.points,
            sw.down,
            sw.continue_state
        ),
        (SweepParam::Backlash, 2e-5, 1e-4, 30, true, true)
    );
    sw.validate().unwrap();
    for bad in ["sweep.down=yes", "sweep.points=3.5", "sweep.param=mesh.km"] {
        assert!(s.apply_assignment(bad).is_err(), "{bad}");
    }
    // The range is checked when the sweep starts: outside b's slider range.
    s.apply_assignment("sweep.to=1").unwrap();
    assert!(s.sweep.validate().is_err());

    // A script's sweep is checked with the settings of its frame: switching to b while the
    // range is still ω's is refused, setting the range first is not.
    let d = AppState::default();
    let bad = [parse_script("frame=5:sweep.param=mesh.b,sweep=start").unwrap()];
    let e = check_script(&d, &bad)
        .expect_err("ω's range for b")
        .to_string();
    assert!(e.contains("frame=5") && e.contains("sweep=start"), "{e}");
    let good =
        [
            parse_script("frame=5:sweep.param=mesh.b,sweep.from=2e-5,sweep.to=1e-4,sweep=start")
                .unwrap(),
        ];
    check_script(&d, &good).unwrap();
}

/// The previous sweep is drawn under the current one only when the two differ in nothing but
/// direction, continuation and range (else the grey points would mislead).
#[test]
fn previous_sweep_is_overlaid_only_when_comparable() {
    use gearscope::app::scenes::bifurcation_scene;
    use gearscope::app::sweep_worker::SweepOutcome;
    use gearscope_core::sweep::{run_sweep, SweepSpec};
    use gearscope_render::scene::PanelKind;
    let outcome = |spec: SweepSpec, params: Params| {
        let spec = SweepSpec {
            t_min: 2e-3,
            periods: 1.0,
            ..spec
        };
        let points = run_sweep(&params, &spec, None, &|| {}).expect("runs");
        SweepOutcome {
            spec,
            params,
            points,
            elapsed_s: 0.0,
        }
    };
    let b_sweep = |down: bool, omega: f64| {
        let mut spec = SweepSpec::omega_default(2e-5, 1e-4, 3);
        spec.param = "mesh.b".into();
        spec.omega = omega;
        spec.down = down;
        spec.continue_state = true;
        spec
    };
    let p = Params::default_set();
    let up = outcome(b_sweep(false, 2000.0), p.clone());
    let mut p_other_b = p.clone();
    p_other_b.mesh.b = 7e-5; // the slider's b: swept over, so irrelevant
    let down = outcome(b_sweep(true, 2000.0), p_other_b);
    let other_speed = outcome(b_sweep(false, 3000.0), p.clone());
    let legend_of = |now: &SweepOutcome, before: &SweepOutcome| -> Vec<String> {
        let scene = bifurcation_scene(Some(now), Some(before), None, 1.0);
        match &scene.panels[0].kind {
            PanelKind::Plot(plot) => plot.legend.iter().map(|(l, _)| l.clone()).collect(),
            _ => panic!("a plot"),
        }
    };
    assert!(legend_of(&down, &up).contains(&"previous sweep (up)".to_string()));
    assert!(!legend_of(&down, &other_speed)
        .iter()
        .any(|l| l.starts_with("previous")));
}

/// A sweep with λ1 at every point (the sweep panel's checkbox) gives the bifurcation view its
/// λ1 strip under the diagrams.
#[test]
fn bifurcation_view_gains_the_lyapunov_strip() {
    use gearscope::app::scenes::bifurcation_scene;
    use gearscope::app::sweep_worker::SweepOutcome;
    use gearscope_core::sweep::run_sweep;
    let mut s = AppState::default();
    s.apply_assignment("sweep.lyapunov=true").unwrap();
    s.apply_assignment("sweep.points=3").unwrap();
    s.apply_assignment("sweep.from=3000").unwrap();
    s.apply_assignment("sweep.to=4000").unwrap();
    s.check_sweep().unwrap();
    let spec = s.sweep_spec();
    assert!(spec.lyapunov.is_some());
    let spec = gearscope_core::sweep::SweepSpec {
        t_min: 0.02,
        ..spec
    };
    let points = run_sweep(&s.params, &spec, None, &|| {}).expect("runs");
    assert!(points.iter().all(|p| matches!(p.lyapunov, Some(Ok(_)))));
    let outcome = SweepOutcome {
        spec,
        params: s.params.clone(),
        points,
        elapsed_s: 0.0,
    };
    let scene = bifurcation_scene(Some(&outcome), None, None, 1.6);
    assert_eq!(scene.panels.len(), 3, "two diagrams and the λ1 strip");
    // The diagrams stay above the strip.
    assert!(scene.panels[..2]
        .iter()
        .all(|p| p.area[3] <= scene.panels[2].area[1]));
}
