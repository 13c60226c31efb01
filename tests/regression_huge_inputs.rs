//! Issue #12.3: huge speeds and run lengths panicked ("capacity overflow") or aborted
//! allocating tens to hundreds of GB, because the size guard looked at the requested step and
//! not at the step actually used; `--params` read an endless file until memory ran out. Each
//! is now refused at once, naming what is too large and the flag that raises the limit.
mod common;
use common::{argv, gearscope, on_thread, s, temp_dir};
use std::time::{Duration, Instant};

/// Runs and checks a clear refusal: exit 1, quickly, with the needles in the message.
fn refused(args: &[&str], needles: &[&str]) {
    let t0 = Instant::now();
    let (code, _, err) = gearscope(args);
    assert_eq!(code, 1, "{args:?}: exit {code}\n{err}");
    assert!(
        t0.elapsed() < Duration::from_secs(20),
        "{args:?} took {:?}",
        t0.elapsed()
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` missing from: {err}");
    }
    assert!(err.lines().count() <= 3, "{args:?}: a long message: {err}");
}

/// [`refused`] for a command line without paths, split as [`argv`] splits it.
fn refused_line(line: &str, needles: &[&str]) {
    refused(&argv(line, &[]), needles);
}

#[test]
fn astronomic_speeds_are_refused_not_a_panic() {
    refused_line(
        "simulate --omega 1e300 --t-end 0.01",
        &["too large", "--max-steps"],
    );
    refused_line(
        "simulate --omega 1e12 --t-end 0.01",
        &["too large", "samples"],
    );
    let d = temp_dir("huge-sweep");
    refused(
        &argv(
            "sweep --from 1e299 --to 1e300 --points 3 --out",
            &[s(&d.join("o"))],
        ),
        &["too large"],
    );
    assert!(!d.join("o").exists(), "a refused sweep leaves no directory");
}

#[test]
fn runs_whose_window_does_not_fit_in_memory_are_refused() {
    refused_line(
        "simulate --omega 1000 --t-end 2000",
        &["memory", "--max-memory-gb"],
    );
}

#[test]
fn limits_can_be_raised_and_are_checked_themselves() {
    refused_line(
        "simulate --omega 1000 --t-end 0.01 --max-steps=-1",
        &["--max-steps"],
    );
    // A limit below the run's size refuses a run that is fine by default.
    refused_line(
        "simulate --omega 1000 --t-end 0.01 --max-steps 1000",
        &["steps"],
    );
}

#[test]
fn a_parameter_file_that_is_too_large_is_refused() {
    let d = temp_dir("big-params");
    let big = d.join("zeros.toml");
    std::fs::write(&big, vec![0u8; 2_000_000]).unwrap();
    refused(
        &["params", "--params", s(&big)],
        &["zeros.toml", "larger than"],
    );
    // An endless source (a FIFO fed by a writer that never stops) is read only that far.
    let fifo = d.join("endless.toml");
    common::mkfifo(&fifo);
    let writer = on_thread(&fifo, |fifo| {
        use std::io::Write;
        if let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(fifo) {
            let block = [b'#'; 65536];
            while f.write_all(&block).is_ok() {}
        }
    });
    refused(&["params", "--params", s(&fifo)], &["larger than"]);
    writer.join().unwrap();
}

/// Review of #12: a sweep's points are kept together until their queues end, so the memory
/// limit holds for their sum, not only for each point.
#[test]
fn a_sweep_whose_points_do_not_fit_together_is_refused() {
    let d = temp_dir("sweep-total");
    refused(
        &argv(
            "sweep --from 100 --to 200 --points 20000 --out",
            &[s(&d.join("o"))],
        ),
        &["20000 points", "memory"],
    );
}

/// Review of #12: number flags are read as written, like parameters.
#[test]
fn number_flags_that_an_f64_cannot_hold_are_refused() {
    refused_line(
        "simulate --omega 1e-400 --t-end 0.01",
        &["1e-400", "underflows"],
    );
    refused_line("simulate --omega 1000 --t-end 1e309", &["1e309"]);
    refused_line(
        "simulate --omega 1000 --t-end 0.01 --initial y1=1e-400",
        &["y1", "underflows"],
    );
}
