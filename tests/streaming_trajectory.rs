//! Issue #12.3: `simulate --out` held every trajectory row in memory (it aborted near 2.5 GB
//! at --t-end 10). The trajectory now streams into its file: 10^8 rows go through a FIFO here
//! (a reader counts them and throws them away, so no disk is needed) while the process's
//! resident memory is sampled; it must stay bounded, far below the ~22 GB of text written.
mod common;
use common::{mkfifo, on_thread, s, temp_dir};
use std::io::Read;
use std::process::{Command, Stdio};

const ROWS: u64 = 100_000_000;
/// Resident memory allowed [kB]: the binary, the GPU-free core and a 0.1 % steady window.
const MAX_RSS_KB: u64 = 300_000;

fn rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
}

#[test]
fn a_trajectory_of_1e8_rows_streams_with_bounded_memory() {
    let d = temp_dir("stream");
    let fifo = d.join("trajectory.csv");
    mkfifo(&fifo);
    // dt = 2.5e-7 s shortened to whole steps per revolution: 25 s is ~1e8 steps, all written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_gearscope"))
        .args([
            "simulate",
            "--omega",
            "3000",
            "--t-end",
            "25",
            "--transient",
            "0.999",
            "--every",
            "1",
            "--out",
            s(&fifo),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let pid = child.id();
    let reader = on_thread(&fifo, |fifo| {
        let mut f = std::fs::File::open(fifo).expect("open the FIFO");
        let mut buf = vec![0u8; 1 << 20];
        let mut lines = 0u64;
        loop {
            match f.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => lines += buf[..n].iter().filter(|&&b| b == b'\n').count() as u64,
            }
        }
        lines
    });
    let mut max_rss = 0;
    while child.try_wait().expect("waits").is_none() {
        if let Some(kb) = rss_kb(pid) {
            max_rss = max_rss.max(kb);
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("done");
    let lines = reader.join().expect("reader");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    eprintln!("{lines} lines streamed, peak resident memory {max_rss} kB");
    assert!(lines > ROWS, "{lines} lines (header + rows)");
    assert!(
        max_rss > 0 && max_rss < MAX_RSS_KB,
        "peak resident memory {max_rss} kB"
    );
}
