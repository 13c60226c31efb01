//! File output: every file is written to a temporary sibling and renamed into place, so a
//! reader never sees a half-written file.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `path` atomically: `fill` writes into a buffered temporary file that replaces `path`
/// only once everything succeeded.
pub fn write_atomic<F>(path: &Path, fill: F) -> std::io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let tmp = temp_sibling(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp_name = format!(".{name}.tmp-{}", std::process::id());
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp_name),
        _ => PathBuf::from(tmp_name),
    }
}

/// Formats a float for CSV: shortest representation that round-trips.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

/// Header of the trajectory CSV (`gearscope simulate --out`, the app's trajectory export).
pub const TRAJECTORY_HEADER: &str = "t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta,Fm";

/// One trajectory CSV row (no newline) in the column order of [`TRAJECTORY_HEADER`].
pub fn trajectory_row(s: &crate::solver::Sample) -> String {
    let cols = [
        s.t,
        s.q[0],
        s.q[1],
        s.q[2],
        s.q[3],
        s.v[0],
        s.v[1],
        s.v[2],
        s.v[3],
        s.delta,
        s.mesh_force,
    ];
    cols.map(num).join(",")
}
