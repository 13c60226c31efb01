//! Issue #20.11: `bench` checked nothing: `--t-sim 1e300` ran for minutes, `--t-sim NaN`
//! printed NaN and `--t-sim 0` printed 0 steps/s, both with exit code 0. Its run length is
//! checked as every command's runs are, before any work.
mod common;
use common::{argv, binary, outcome};
use std::time::{Duration, Instant};

/// Runs `gearscope ARGS` for at most `limit`: Some((exit code, stdout, stderr)), or None when it
/// had to be killed.
fn gearscope_within(args: &[&str], limit: Duration) -> Option<(i32, String, String)> {
    let mut child = std::process::Command::new(binary())
        .args(args)
        .env("TMPDIR", env!("CARGO_TARGET_TMPDIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs gearscope");
    let start = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Some(outcome(&child.wait_with_output().expect("output")))
}

#[test]
fn bad_run_lengths_are_refused_before_any_work() {
    for (t_sim, needle) in [
        ("1e300", "--max-steps"),
        ("NaN", "--t-sim"),
        ("0", "--t-sim"),
        ("-1", "--t-sim"),
        ("1e-400", "1e-400"),
        ("1e-6", "revolution"),
    ] {
        // `--t-sim=VALUE`: a value that starts with `-` is the value, not a flag.
        let t_arg = format!("--t-sim={t_sim}");
        let args = ["bench", "--no-sweep", t_arg.as_str()];
        let (code, out, err) = gearscope_within(&args, Duration::from_secs(30))
            .unwrap_or_else(|| panic!("--t-sim {t_sim}: still running after 30 s"));
        assert_eq!(code, 1, "--t-sim {t_sim}: {out}{err}");
        assert!(err.contains(needle), "--t-sim {t_sim}: {err}");
        assert!(
            !out.contains("NaN") && !out.contains("inf"),
            "--t-sim {t_sim}: {out}"
        );
    }
    // The limits are the ones every command takes, and the advice names bench's own flag.
    let args = argv("bench --no-sweep --t-sim 0.1 --max-steps 1e5", &[]);
    let (code, _, err) = gearscope_within(&args, Duration::from_secs(30)).expect("refused at once");
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--t-sim") && err.contains("--max-steps") && !err.contains("--t-end"),
        "{err}"
    );
}

#[test]
fn a_short_measurement_reports_finite_throughput() {
    let args = argv("bench --no-sweep --method newmark --t-sim 0.003", &[]);
    let (code, out, err) = gearscope_within(&args, Duration::from_secs(60)).expect("finishes");
    assert_eq!(code, 0, "{err}");
    let rates: Vec<f64> = out
        .lines()
        .filter(|l| l.starts_with("newmark"))
        .map(|l| {
            l.split_whitespace()
                .nth(2)
                .and_then(|x| x.parse().ok())
                .unwrap_or(f64::NAN)
        })
        .collect();
    assert_eq!(rates.len(), 2, "one case and the lockstep lanes: {out}");
    for r in rates {
        assert!(r.is_finite() && r > 0.0, "{r} steps/s: {out}");
    }
}
