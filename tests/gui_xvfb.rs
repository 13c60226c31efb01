//! The real app under a virtual X server: starts, renders frames on the (software) adapter,
//! takes a scripted parameter change and saves a screenshot that must be the window with its
//! views: window-sized, many colours, text in the side panel, content in every view cell.
mod common;
use common::run_gui;
use std::path::{Path, PathBuf};
use std::process::Command;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 800;

/// A fresh directory per test (tests run in parallel threads of one process).
fn temp_dir(test: &str) -> PathBuf {
    let d = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-gui-xvfb-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("creating a temporary directory");
    d
}

/// [`run_gui`], which must succeed: its stderr.
fn gui_succeeds(dir: &Path, args: &[&str]) -> String {
    let out = run_gui(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "gearscope gui failed:\n{stderr}");
    stderr
}

#[test]
fn window_renders_views_reacts_to_a_script_and_saves_a_screenshot() {
    let dir = temp_dir("screenshot");
    let shot = dir.join("shot.png");
    let stderr = gui_succeeds(
        &dir,
        &[
            "--no-state",
            "--frames",
            "36",
            "--set",
            "mesh.er=2e-5",
            "--script",
            "frame=12:mesh.b=3e-5,omega=2500",
            // The live integrator switch, in the real app.
            "--script",
            "frame=20:method=adaptive,rtol=1e-8",
            "--screenshot",
            shot.to_str().expect("utf-8 temp path"),
        ],
    );
    assert!(
        stderr.contains("frame 12: applied mesh.b=3e-5") && stderr.contains("applied omega=2500"),
        "the scripted change was not applied:\n{stderr}"
    );
    assert!(
        stderr.contains("frame 20: applied method=adaptive"),
        "the integrator switch was not applied:\n{stderr}"
    );
    let img = image::open(&shot)
        .unwrap_or_else(|e| panic!("reading {}: {e}\n{stderr}", shot.display()))
        .to_rgba8();
    assert_eq!((img.width(), img.height()), (WIDTH, HEIGHT), "window-sized");

    // Many colours: anti-aliased text, plots, gears, the waterfall's shading.
    let mut colours: Vec<u32> = img.pixels().map(|p| u32::from_le_bytes(p.0)).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 1000,
        "only {} colours: blank window?",
        colours.len()
    );

    // Text in the side panel: many dark pixels on a light background in its first 250 px.
    let luma = |x: u32, y: u32| {
        let p = img.get_pixel(x, y).0;
        (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32) as u8
    };
    let mut dark = 0;
    let mut light = 0;
    for y in 0..HEIGHT {
        for x in 0..250 {
            match luma(x, y) {
                0..=90 => dark += 1,
                200..=255 => light += 1,
                _ => {}
            }
        }
    }
    assert!(
        dark > 800 && light > 100_000,
        "side panel text missing: {dark} dark, {light} light px"
    );

    // Every view cell (3 × 2 right of the side panel) holds a drawing, not a flat fill.
    for row in 0..2 {
        for col in 0..3 {
            let (x0, y0) = (330 + col * 310, 40 + row * 400);
            let mut seen: Vec<[u8; 4]> = Vec::new();
            for y in (y0..y0 + 330).step_by(3) {
                for x in (x0..x0 + 280).step_by(3) {
                    let p = img.get_pixel(x, y).0;
                    if !seen.contains(&p) && seen.len() < 64 {
                        seen.push(p);
                    }
                }
            }
            assert!(
                seen.len() >= 16,
                "view cell ({row}, {col}) looks blank: {} colours",
                seen.len()
            );
        }
    }
}

#[test]
fn bad_options_fail_with_a_message_before_opening_a_window() {
    let dir = temp_dir("bad-options");
    let out = Command::new(env!("CARGO_BIN_EXE_gearscope"))
        .args([
            "gui",
            "--no-state",
            "--frames",
            "2",
            "--script",
            "frame=1:mesh.b",
        ])
        .env("XDG_CONFIG_HOME", dir.join("config"))
        .output()
        .expect("running gearscope gui");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("key=value"));
    // The whole script is checked before the window opens: a misspelt key or an
    // out-of-range value at a later frame is an error naming it, not a message in the window.
    for (step, needle) in [
        ("frame=3:mesh.e_r=1e-5", "mesh.e_r"),
        ("frame=3:omega=1e6", "omega"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_gearscope"))
            .args(["gui", "--no-state", "--frames", "5", "--script", step])
            .env("XDG_CONFIG_HOME", dir.join("config"))
            .output()
            .expect("running gearscope gui");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{step}: {err}");
        assert!(
            err.contains(needle) && err.contains("frame=3"),
            "{step}: {err}"
        );
    }
    let out = Command::new(env!("CARGO_BIN_EXE_gearscope"))
        .args(["gui", "--screenshot", "x.png"])
        .output()
        .expect("running gearscope gui");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--frames"));
}

/// The export buttons' path, scripted: a view and the whole window as PNG at the chosen size
/// (offscreen, as the headless figures) with SVG and PDF beside, the waterfall as PNG + CSV, the trajectory and
/// spectrum as CSV; a second export of the same thing never overwrites the first.
#[test]
fn scripted_exports_write_every_kind_at_the_chosen_size() {
    let dir = temp_dir("exports").join("exports");
    let parent = dir.parent().expect("has a parent").to_path_buf();
    let stderr = gui_succeeds(
        &parent,
        &[
            "--no-state",
            "--frames",
            "160",
            "--script",
            &format!(
                "frame=5:export.dir={},export.width=640,export.height=400,export.vector=true",
                dir.display()
            ),
            "--script",
            "frame=150:export=view:phase,export=window,export=waterfall,export=trajectory",
            "--script",
            "frame=155:export=view:phase",
        ],
    );
    assert!(!stderr.contains("export failed"), "{stderr}");
    for (name, size) in [
        ("phase.png", Some((640, 400))),
        ("phase-1.png", Some((640, 400))),
        ("window.png", Some((640, 400))),
        ("waterfall.png", Some((640, 400))),
        ("waterfall.csv", None),
        ("trajectory.csv", None),
        ("trajectory.spectrum.csv", None),
        ("phase.svg", None),
        ("phase.pdf", None),
        ("window.svg", None),
        ("window.pdf", None),
        ("waterfall.svg", None),
    ] {
        let path = dir.join(name);
        assert!(path.is_file(), "{} missing:\n{stderr}", path.display());
        match size {
            Some((w, h)) => {
                let img = image::open(&path)
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                    .to_rgba8();
                assert_eq!((img.width(), img.height()), (w, h), "{name}");
            }
            None if name.ends_with(".pdf") => {
                let bytes = std::fs::read(&path).expect("readable");
                assert!(bytes.starts_with(b"%PDF-"), "{name} is not a PDF");
            }
            None => {
                let text = std::fs::read_to_string(&path).expect("readable");
                assert!(
                    text.lines().count() > 10,
                    "{name} has {} lines",
                    text.lines().count()
                );
            }
        }
    }
}

/// The regime map starts from a script, fills in in the background while the window keeps
/// drawing frames, and the window exits cleanly with the map job still running.
#[test]
fn the_regime_map_runs_in_the_background_of_the_window() {
    let dir = temp_dir("map");
    let stderr = gui_succeeds(
        &dir,
        &[
            "--no-state",
            "--frames",
            "40",
            "--script",
            "frame=2:map=start",
        ],
    );
    assert!(
        stderr.contains("frame 2: started the map"),
        "the map did not start:\n{stderr}"
    );
}
