//! Issue #20.12: messages that misled. Figure errors advised flags the figure command has not
//! (`--t-end`, `--max-steps`, `--points`); a merge said "written by gearscope 0.1.0; this is
//! 0.1.0"; a successful map or merge printed "XDG_RUNTIME_DIR is invalid" and left its runtime
//! directory behind; `slurm --dry-run` printed commands that sh splits; `gui --screenshot b.jpg`
//! wrote PNG bytes; `--initial y1=1,y1=2`, `--initial y1=…` with the 2-DOF model, `--lyapunov
//! --no-lyapunov` and a step longer than the mesh period were accepted silently; `--t-end` was
//! rounded up to whole revolutions without a word.
mod common;
use common::{binary, gearscope, gearscope_line, line_exits, s, temp_dir};
use std::path::Path;

#[test]
fn figure_errors_advise_the_figure_commands_own_flags() {
    let d = temp_dir("msg-figure-advice");
    let (svg1, svg2, md) = (d.join("g.svg"), d.join("b.svg"), d.join("r.md"));
    for (line, path, own) in [
        // Too many steps.
        ("figure gears --dt 1e-12 --out", &svg1, "--dt"),
        // Too much memory.
        (
            "figure bifurcation-b --section-points 1000 --dt 1e-9 --out",
            &svg2,
            "--section-points",
        ),
        // An inertia that asks for every step to be kept, at paper quality.
        ("reproduce --set gear.J1=1e-300 --out", &md, "--quality"),
    ] {
        let (code, _, err) = gearscope_line(line, &[s(path)]);
        assert_eq!(code, 1, "{line}: {err}");
        assert!(err.contains(own), "{line}: {err}");
        for foreign in [
            "--t-end",
            "--max-steps",
            "--points",
            "--t-min",
            "--max-memory-gb",
        ] {
            assert!(
                !err.contains(foreign),
                "{line}: advises {foreign}, which it has not: {err}"
            );
        }
        assert!(!path.exists());
    }
}

/// Sets `id` in the JSON file `path` to one the spec does not give.
fn change_id(path: &Path) {
    let mut j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("spec file")).expect("json");
    j["id"] = "0000000000000000".into();
    std::fs::write(path, j.to_string()).expect("writes");
}

#[test]
fn a_refused_merge_says_what_differs() {
    let d = temp_dir("msg-merge-id");
    let v = env!("CARGO_PKG_VERSION");
    let (sweep, map) = (d.join("sweep"), d.join("map"));
    let (code, _, err) = gearscope_line(
        "sweep --from 1000 --to 2000 --points 2 --t-min 0.01 --periods 1 --no-lyapunov \
         --shard 0/1 --out",
        &[s(&sweep)],
    );
    assert_eq!(code, 0, "{err}");
    change_id(&d.join("sweep.shards").join("sweep-spec.json"));
    let (code, _, err) = gearscope_line(
        "map --x omega --x-from 1000 --x-to 2000 --nx 2 --y mesh.b --y-from 3e-5 --y-to 6e-5 \
         --ny 1 --t-min 0.01 --periods 1 --no-lyapunov --no-figures --shard 0/1 --out",
        &[s(&map)],
    );
    assert_eq!(code, 0, "{err}");
    change_id(&map.join("map-spec.json"));
    for dir in [&sweep, &map] {
        let (code, _, err) = gearscope(&["merge", s(dir), "--no-figures"]);
        assert_eq!(code, 1, "{err}");
        assert!(
            !err.contains(&format!("this is {v}")),
            "a version mismatch between equal versions: {err}"
        );
        assert!(
            err.contains("0000000000000000") && err.contains("id"),
            "{err}"
        );
    }
}

/// Runs gearscope without an XDG runtime directory and with `tmp` as its temp dir: (exit
/// code, stderr).
fn without_runtime_dir(args: &[&str], tmp: &Path) -> (i32, String) {
    let out = std::process::Command::new(binary())
        .args(args)
        .env_remove("XDG_RUNTIME_DIR")
        .env("TMPDIR", tmp)
        .env("XDG_CONFIG_HOME", tmp.join("config"))
        .output()
        .expect("runs gearscope");
    let (code, _, err) = common::outcome(&out);
    (code, err)
}

#[test]
fn drawing_commands_keep_the_gpu_drivers_quiet_and_leave_no_runtime_dir() {
    let d = temp_dir("msg-xdg");
    let tmp = d.join("tmp");
    std::fs::create_dir_all(&tmp).expect("tmp");
    let (map, shards, png) = (d.join("map"), d.join("shards"), d.join("gears.png"));
    let map_line = "map --x omega --x-from 1000 --x-to 2000 --nx 2 --y mesh.b --y-from 3e-5 \
                    --y-to 6e-5 --ny 2 --t-min 0.01 --periods 1 --no-lyapunov";
    let runs: Vec<Vec<&str>> = vec![
        common::argv(map_line, &["--out", s(&map)]),
        common::argv(map_line, &["--shard", "0/1", "--out", s(&shards)]),
        vec!["merge", s(&shards)],
        common::argv("figure gears --width 320 --height 200 --out", &[s(&png)]),
    ];
    for args in &runs {
        let (code, err) = without_runtime_dir(args, &tmp);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(!err.contains("XDG_RUNTIME_DIR"), "{args:?}: {err}");
        let left: Vec<String> = common::file_names_where(&tmp, |n| n.starts_with("gearscope-xdg"));
        assert!(left.is_empty(), "{args:?} left {left:?} in its temp dir");
    }
    assert!(map.join("map-impact.png").is_file() && shards.join("map-impact.png").is_file());
}

#[test]
fn slurm_dry_run_prints_commands_that_sh_runs_as_printed() {
    let d = temp_dir("msg-slurm-quoting");
    let out = d.join("a map; with spaces");
    let (code, stdout, err) = gearscope_line(
        "slurm map --x omega --x-from 1000 --x-to 2000 --nx 2 --y mesh.b --y-from 3e-5 \
         --y-to 6e-5 --ny 1 --no-lyapunov --array 2 --dry-run --sbatch-options --comment=a;b --out",
        &[s(&out)],
    );
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    for (line, script) in lines.iter().zip(["shards.sbatch", "merge.sbatch"]) {
        let rest = line.strip_prefix("sbatch ").expect("an sbatch command");
        // sh splits the line into the arguments sbatch gets.
        let split = std::process::Command::new("sh")
            .args(["-c", &format!("printf '%s\\n' {rest}")])
            .output()
            .expect("sh runs");
        let args: Vec<String> = String::from_utf8_lossy(&split.stdout)
            .lines()
            .map(String::from)
            .collect();
        assert!(
            args.contains(&"--comment=a;b".to_string()),
            "{line}: {args:?}"
        );
        let path = args.last().expect("the script");
        assert!(
            path.ends_with(&format!("a map; with spaces/slurm/{script}")),
            "{line}: {args:?}"
        );
    }
}

#[test]
fn a_screenshot_that_is_not_png_is_refused_before_the_window_opens() {
    let d = temp_dir("msg-screenshot");
    let jpg = d.join("b.jpg");
    let (code, _, err) = gearscope(&["gui", "--frames", "1", "--screenshot", s(&jpg)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("b.jpg") && err.contains(".png"), "{err}");
    assert!(!jpg.exists());
}

#[test]
fn contradictory_or_ignored_inputs_are_refused() {
    // Outputs, where a command names one, only in this test's directory (none is written).
    let d = temp_dir("msg-refused-inputs");
    let (sweep, svg) = (d.join("sweep"), d.join("g.svg"));
    let (sweep_out, svg_out) = ([s(&sweep)], [s(&svg)]);
    for (line, code, needles) in [
        (
            "simulate --omega 1000 --t-end 0.01 --initial y1=1e-6,y1=2e-6",
            1,
            &["y1", "twice"][..],
        ),
        (
            "simulate --omega 1000 --t-end 0.01 --model 2dof --initial dy1=1e-3",
            1,
            &["dy1", "2dof"][..],
        ),
        (
            "simulate --omega 1000 --t-end 0.01 --lyapunov --no-lyapunov",
            2,
            &["--lyapunov", "--no-lyapunov"][..],
        ),
        (
            "sweep --from 1000 --to 1000 --points 1 --lyapunov --no-lyapunov --out",
            2,
            &["--no-lyapunov"][..],
        ),
        // The mesh period at 3000 rad/s is 4.2e-5 s.
        (
            "simulate --omega 3000 --t-end 0.01 --dt 1e-4",
            1,
            &["dt", "0.0001", "mesh period", "4.18879"][..],
        ),
        (
            "figure gears --omega 1e9 --out",
            1,
            &["--dt", "mesh period"][..],
        ),
    ] {
        // The two lines that end in --out get their path here.
        let rest: &[&str] = match line.rsplit(' ').next() {
            Some("--out") if line.starts_with("sweep") => &sweep_out,
            Some("--out") => &svg_out,
            _ => &[],
        };
        let (got, _, err) = gearscope_line(line, rest);
        assert_eq!(got, code, "{line}: {err}");
        for n in needles {
            assert!(err.contains(n), "{line}: no `{n}` in {err}");
        }
    }
    assert!(!sweep.exists() && !svg.exists());
    // Refused before any work: no sweep directory.
    let out = d.join("sweep-dt");
    let err = line_exits(
        1,
        "sweep --from 1000 --to 3000 --points 2 --dt 5e-5 --out",
        &[s(&out)],
    );
    assert!(err.contains("mesh period"), "{err}");
    assert!(!out.exists());
}

#[test]
fn simulate_says_once_when_it_rounds_t_end_up() {
    let (code, _, err) = gearscope_line("simulate --omega 6000 --t-end 0.02", &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.matches("--t-end").count(), 1, "{err}");
    assert!(
        err.contains("--t-end = 0.02 s is run to 0.02094395"),
        "the used length, 20 revolutions: {err}"
    );
    // A whole number of revolutions is run as given.
    let whole = (20.0 * std::f64::consts::TAU / 6000.0).to_string();
    let (code, _, err) = gearscope_line("simulate --omega 6000 --t-end", &[whole.as_str()]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("--t-end"), "{err}");
}
