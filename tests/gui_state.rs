//! The app's state logic without a window: sliders ↔ parameters, validation, scripts, export
//! paths, the remembered window state, and the live simulation stepped synchronously.

use gearscope::app::script::{check_script, parse_script, ScriptCommand};
use gearscope::app::state::*;
use gearscope_core::live::LiveRun;
use gearscope_core::params::{Params, BACKLASH, ERROR_AMPLITUDE, OMEGA};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-gui-state-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn slider_positions_map_both_ways_and_b_is_logarithmic() {
    for q in SLIDERS {
        let s = slider_span(q).unwrap();
        assert_eq!(from_position(&s, 0.0), s.min);
        assert_eq!(from_position(&s, 1.0), s.max);
        for u in [0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
            let v = from_position(&s, u);
            assert!((to_position(&s, v) - u).abs() < 1e-12, "{} u = {u}", q.key);
        }
        // Out of range and non-finite positions clamp instead of producing garbage.
        assert_eq!(from_position(&s, -3.0), s.min);
        assert_eq!(from_position(&s, f64::NAN), s.min);
        assert_eq!(to_position(&s, 1e9), 1.0);
    }
    let b = slider_span(&BACKLASH).unwrap();
    assert!(b.log);
    assert_eq!((b.min, b.max), (1e-6, 2e-4));
    // Half-way on a log slider is the geometric mean.
    let mid = from_position(&b, 0.5);
    assert!((mid - (b.min * b.max).sqrt()).abs() < 1e-18);
    let w = slider_span(&OMEGA).unwrap();
    assert_eq!((w.min, w.max), (200.0, 6000.0));
    assert_eq!(slider_span(&ERROR_AMPLITUDE).unwrap().max, 6e-5);
    // The names scripts and `--set` use.
    for (name, key) in [
        ("omega", "omega"),
        ("mesh.b", "mesh.b"),
        ("b", "mesh.b"),
        ("mesh.er", "mesh.er"),
        ("er", "mesh.er"),
        ("e_r", "mesh.er"),
    ] {
        assert_eq!(slider_by_name(name).map(|q| q.key), Some(key), "{name}");
    }
    assert!(slider_by_name("mesh.km").is_none());
    // A quantity without a slider has no span to set it on.
    let km = gearscope_core::params::quantity("mesh.km").unwrap();
    assert!(slider_span(km).is_err());
    assert!(AppState::default().set_slider(km, 1e8).is_err());
}

#[test]
fn slider_changes_go_through_parameter_validation() {
    let mut s = AppState::default();
    s.set_slider(&BACKLASH, 3e-5).unwrap();
    assert_eq!(s.params.mesh.b, 3e-5);
    s.set_slider_position(&OMEGA, 1.0).unwrap();
    assert_eq!(s.omega, 6000.0);
    s.set_slider(&ERROR_AMPLITUDE, 0.0).unwrap();
    assert_eq!(s.params.mesh.er, 0.0);

    // Out of the slider range: an error naming the range, nothing changes.
    let before = s.clone();
    let e = s.set_slider(&OMEGA, 10.0).unwrap_err().to_string();
    assert!(e.contains("ω") && e.contains("6e3"), "{e}");
    assert!(s.set_slider(&BACKLASH, f64::NAN).is_err());
    assert!(s.set_slider(&ERROR_AMPLITUDE, -1e-6).is_err());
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

/// The swept quantity is saved by its registry key; older state files, which saved the
/// variant names of the enum it replaced, still load; an unknown name is refused with the
/// file's message (defaults, never a panic).
#[test]
fn saved_sweep_parameter_reads_keys_and_old_names() {
    let d = temp_dir("sweep-param");
    let path = d.join("window-state.json");
    let mut s = AppState::default();
    for a in ["sweep.param=mesh.er", "sweep.from=0", "sweep.to=5e-5"] {
        s.apply_assignment(a).unwrap();
    }
    save_state(&path, &s).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(r#""param": "mesh.er""#), "{text}");
    let (back, msg) = load_state(&path);
    assert_eq!(msg, None);
    assert_eq!(back, s);

    for (saved, key, from, to) in [
        ("Omega", "omega", 300.0, 5000.0),
        ("Backlash", "mesh.b", 2e-5, 1e-4),
        ("ErrorAmplitude", "mesh.er", 0.0, 5e-5),
        ("mesh.b", "mesh.b", 2e-5, 1e-4),
    ] {
        let json =
            format!(r#"{{"sweep": {{"param": "{saved}", "from": {from:e}, "to": {to:e}}}}}"#);
        std::fs::write(&path, &json).unwrap();
        let (back, msg) = load_state(&path);
        assert_eq!(msg, None, "{json}");
        assert_eq!(
            (back.sweep.param.key, back.sweep.from, back.sweep.to),
            (key, from, to),
            "{json}"
        );
    }

    std::fs::write(&path, r#"{"sweep": {"param": "mesh.km"}}"#).unwrap();
    let (back, msg) = load_state(&path);
    assert_eq!(back, AppState::default());
    let msg = msg.expect("a message");
    assert!(
        msg.contains("not a valid") && msg.contains("mesh.km"),
        "{msg}"
    );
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

#[test]
fn a_remembered_tolerance_out_of_range_is_repaired() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-rtol-{}", std::process::id()));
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
            sw.param.key,
            sw.from,
            sw.to,
            sw.points,
            sw.down,
            sw.continue_state
        ),
        (BACKLASH.key, 2e-5, 1e-4, 30, true, true)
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
