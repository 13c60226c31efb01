//! Issue #20.3: two `simulate --force` runs at once mixed their outputs (one run's trajectory
//! beside the other's summary, 7 of 200 tries): each file was moved into place on its own. Now
//! every output file is locked (`.NAME.lock`, the writer's pid) from its creation until it is
//! in place: a second run into the same files is refused, so the files of one command move as
//! one unit. The same lock guards every command's files (a figure's here).
mod common;
use common::{assert_none_left, binary, file_names_where, gearscope_line, s, temp_dir};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn simulate_args(omega: &str, t_end: &str, d: &Path) -> Vec<String> {
    [
        "simulate", "--omega", omega, "--t-end", t_end, "--every", "1", "--force", "--out",
    ]
    .iter()
    .map(|a| a.to_string())
    .chain([
        s(&d.join("t.csv")).to_string(),
        "--summary".into(),
        s(&d.join("s.json")).to_string(),
    ])
    .collect()
}

fn spawn(args: &[String]) -> std::process::Child {
    Command::new(binary())
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts gearscope")
}

/// The trajectory and the summary in `d` are of one run: the summary's step is the time of
/// the trajectory's second row. Returns that run's ω.
fn one_run(d: &Path) -> f64 {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    let traj = std::fs::read_to_string(d.join("t.csv")).unwrap();
    let t1: f64 = traj
        .lines()
        .nth(2)
        .and_then(|row| row.split(',').next())
        .and_then(|t| t.parse().ok())
        .expect("a second row");
    assert_eq!(
        Some(t1),
        summary["dt"].as_f64(),
        "the trajectory and the summary are of different runs"
    );
    summary["omega"].as_f64().unwrap()
}

#[test]
fn a_second_run_into_files_being_written_is_refused() {
    let d = temp_dir("busy-outputs");
    let first = spawn(&simulate_args("2000", "0.1", &d));
    // Once the first run has opened its outputs (their temporaries exist), a second one starts.
    let t0 = Instant::now();
    while file_names_where(&d, |n| n.contains(".tmp-")).len() < 2 {
        assert!(t0.elapsed() < Duration::from_secs(20), "never opened");
        std::thread::sleep(Duration::from_millis(2));
    }
    let second = spawn(&simulate_args("3000", "0.01", &d))
        .wait_with_output()
        .unwrap();
    let why = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{why}");
    assert!(why.contains("another gearscope"), "{why}");
    let first = first.wait_with_output().unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(one_run(&d), 2000.0, "the first run's files");
    assert_none_left(&d, "", |n| n.starts_with('.'));
}

#[test]
fn two_runs_at_once_never_mix_their_files() {
    let d = temp_dir("race-outputs");
    for round in 0..20 {
        let (a, b) = (
            spawn(&simulate_args("2000", "0.01", &d)),
            spawn(&simulate_args("3000", "0.01", &d)),
        );
        let mut won = 0;
        for out in [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()] {
            let why = String::from_utf8_lossy(&out.stderr);
            match out.status.code() {
                Some(0) => won += 1,
                Some(1) => assert!(why.contains("another gearscope"), "round {round}: {why}"),
                other => panic!("round {round}: exit {other:?}: {why}"),
            }
        }
        assert!(won >= 1, "round {round}: neither run wrote");
        one_run(&d);
        assert_none_left(&d, &format!("round {round}: "), |n| n.starts_with('.'));
    }
}

/// A lock held by a live process (this test's) refuses every command's write into that file,
/// and is left alone.
#[test]
fn a_held_lock_refuses_the_write_of_every_command() {
    let d = temp_dir("held-lock");
    let me = std::process::id().to_string();
    for (out, line) in [
        ("t.csv", "simulate --omega 2000 --t-end 0.01 --out"),
        ("g.svg", "figure gears --out"),
    ] {
        let lock = d.join(format!(".{out}.lock"));
        std::fs::write(&lock, &me).unwrap();
        let (code, _, err) = gearscope_line(line, &[s(&d.join(out))]);
        assert_eq!(code, 1, "{out}: {err}");
        assert!(
            err.contains("another gearscope") && err.contains(&me),
            "{out}: {err}"
        );
        assert!(!d.join(out).exists(), "{out} was written");
        assert_eq!(
            std::fs::read_to_string(&lock).unwrap(),
            me,
            "the lock is kept"
        );
    }
}
