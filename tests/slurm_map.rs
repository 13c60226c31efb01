//! `gearscope slurm map` and `slurm sweep` on a real Slurm: a single-node cluster started for
//! the test (`scripts/slurm-single-node.sh`), a map submitted as a job array with a dependent
//! merge job, compared byte for byte with the single-process run; a lost shard resubmitted
//! alone with `--missing-only`; and a sweep the same way.
//!
//! Where Slurm is not installed (or the test is not root) it says so and passes, unless
//! GEARSCOPE_REQUIRE_SLURM is set (`.ci/run` sets it): then it fails.
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const MAP: &[&str] = &[
    "--x",
    "omega",
    "--x-from",
    "1500",
    "--x-to",
    "5500",
    "--nx",
    "4",
    "--y",
    "mesh.er",
    "--y-from",
    "0",
    "--y-to",
    "3e-5",
    "--ny",
    "3",
    "--t-min",
    "0.01",
    "--periods",
    "0",
    "--no-figures",
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn have(cmd: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {cmd}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The cluster, brought down when the test ends (however it ends).
struct Cluster {
    dir: PathBuf,
    conf: String,
}

impl Cluster {
    fn up(dir: &Path) -> Cluster {
        let out = Command::new("bash")
            .arg(repo().join("scripts/slurm-single-node.sh"))
            .arg("up")
            .arg(dir)
            .output()
            .expect("runs the cluster script");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "the single-node Slurm did not start:\n{}{}",
            stdout,
            String::from_utf8_lossy(&out.stderr)
        );
        let conf = stdout
            .lines()
            .find_map(|l| l.strip_prefix("export SLURM_CONF="))
            .expect("the script prints SLURM_CONF")
            .trim()
            .to_string();
        Cluster {
            dir: dir.to_path_buf(),
            conf,
        }
    }

    fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf);
        c
    }

    /// Waits until none of `jobs` is queued or running.
    fn wait(&self, jobs: &[&str], limit: Duration) {
        let start = Instant::now();
        loop {
            let out = self
                .command("squeue")
                .args(["-h", "-j", &jobs.join(",")])
                .output()
                .expect("squeue");
            if String::from_utf8_lossy(&out.stdout).trim().is_empty() {
                return;
            }
            assert!(
                start.elapsed() < limit,
                "jobs {jobs:?} still queued after {limit:?}:\n{}",
                String::from_utf8_lossy(&out.stdout)
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(repo().join("scripts/slurm-single-node.sh"))
            .arg("down")
            .arg(&self.dir)
            .status();
    }
}

fn gearscope(cluster: Option<&Cluster>, args: &[&str]) -> (i32, String, String) {
    let exe = env!("CARGO_BIN_EXE_gearscope");
    let mut c = match cluster {
        Some(cl) => cl.command(exe),
        None => Command::new(exe),
    };
    let out = c.args(args).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `gearscope ARGS`, on the cluster when one is given, which must succeed: (stdout, stderr).
fn succeeds(cluster: Option<&Cluster>, args: &[&str]) -> (String, String) {
    let (code, out, err) = gearscope(cluster, args);
    assert_eq!(code, 0, "{err}");
    (out, err)
}

/// `COMMAND… FLAGS… --out OUT EXTRA…` as arguments.
fn cli_args<'a>(
    command: &[&'a str],
    flags: &[&'a str],
    out: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut args = command.to_vec();
    args.extend(flags);
    args.extend(["--out", out]);
    args.extend(extra);
    args
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_map_run_as_a_slurm_job_array_merges_to_the_single_runs_bytes() {
    let required = std::env::var_os("GEARSCOPE_REQUIRE_SLURM").is_some();
    let missing: Vec<&str> = ["sbatch", "squeue", "slurmctld", "slurmd", "munged"]
        .into_iter()
        .filter(|c| !have(c))
        .collect();
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !missing.is_empty() || !root {
        let why = format!(
            "Slurm cannot be started here (missing: {missing:?}, root: {root}); install slurm-wlm and munge and run as root"
        );
        assert!(!required, "GEARSCOPE_REQUIRE_SLURM is set: {why}");
        eprintln!("SKIPPED: {why}");
        return;
    }
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("gearscope-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cluster = Cluster::up(&dir.join("cluster"));

    // The single-process run, for comparison.
    let single = dir.join("single");
    let single_s = single.display().to_string();
    succeeds(None, &cli_args(&["map"], MAP, &single_s, &[]));
    let expected = read(&single.join("map.csv"));

    // The same map as three array tasks and a merge after them.
    let cl = dir.join("cluster-map");
    let cl_s = cl.display().to_string();
    let mut args = cli_args(&["slurm", "map"], MAP, &cl_s, &["--array", "3"]);
    let (out, _) = succeeds(Some(&cluster), &args);
    let jobs: Vec<&str> = out.split_whitespace().collect();
    assert_eq!(jobs.len(), 2, "shard job and merge job ids: {out}");
    cluster.wait(&jobs, Duration::from_secs(300));
    let merged = cl.join("map.csv");
    assert!(
        merged.is_file(),
        "the merge job wrote no map.csv; its log:\n{}",
        std::fs::read_to_string(cl.join("slurm/merge.out")).unwrap_or_default()
    );
    assert_eq!(
        read(&merged),
        expected,
        "Slurm map = single run, byte for byte"
    );
    for k in 0..3 {
        assert!(
            cl.join(format!("parts/done-{k}-of-3.json")).is_file(),
            "shard {k}"
        );
    }

    // A lost shard: only it is resubmitted, and the merge runs again after it.
    std::fs::remove_file(cl.join("parts/done-1-of-3.json")).unwrap();
    std::fs::remove_file(cl.join("parts/cells-1-of-3.csv")).unwrap();
    std::fs::remove_file(&merged).unwrap();
    args.push("--missing-only");
    let (out, err) = succeeds(Some(&cluster), &args);
    assert!(err.contains("submitted shards 1 of 3"), "{err}");
    let jobs: Vec<&str> = out.split_whitespace().collect();
    cluster.wait(&jobs, Duration::from_secs(300));
    assert_eq!(read(&merged), expected, "after resubmitting shard 1");

    // A sweep the same way: shards into OUT.shards, the merge writes OUT.
    let sweep: &[&str] = &[
        "--param",
        "omega",
        "--from",
        "500",
        "--to",
        "6000",
        "--points",
        "7",
        "--t-min",
        "0.01",
        "--periods",
        "0",
    ];
    let single = dir.join("sweep-single");
    let single_s = single.display().to_string();
    succeeds(None, &cli_args(&["sweep"], sweep, &single_s, &[]));
    let cl = dir.join("sweep-cluster");
    let cl_s = cl.display().to_string();
    let args = cli_args(&["slurm", "sweep"], sweep, &cl_s, &["--array", "3"]);
    let (out, _) = succeeds(Some(&cluster), &args);
    let jobs: Vec<&str> = out.split_whitespace().collect();
    cluster.wait(&jobs, Duration::from_secs(300));
    for f in [
        "points.csv",
        "bifurcation.csv",
        "waterfall.csv",
        "sweep.json",
    ] {
        assert_eq!(read(&cl.join(f)), read(&single.join(f)), "Slurm sweep {f}");
    }
    drop(cluster);
    let _ = std::fs::remove_dir_all(&dir);
}
