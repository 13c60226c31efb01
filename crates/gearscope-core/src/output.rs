//! File output: every file is written to a temporary sibling and renamed into place, so a
//! reader never sees a half-written file.

use crate::sweep::{SweepPoint, SweepSpec};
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

/// Writes points.csv, bifurcation.csv, waterfall_<signal>.csv and sweep.json.
pub fn write_sweep(dir: &Path, spec: &SweepSpec, points: &[SweepPoint]) -> std::io::Result<()> {
    let name = &spec.param;
    write_atomic(&dir.join("points.csv"), |w| {
        writeln!(
            w,
            "{name},omega,f_r,f_m,b,dt,delta_max,delta_min,delta_mean,delta_rms,separated_fraction,back_contact_fraction,impact,impact_paper,motion,poincare_clusters,diverged"
        )?;
        for pt in points {
            let s = &pt.stats;
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                num(pt.value),
                num(pt.omega),
                num(pt.f_r),
                num(pt.f_m),
                num(pt.b),
                num(pt.dt),
                num(s.delta_max),
                num(s.delta_min),
                num(s.delta_mean),
                num(s.delta_rms),
                s.separated_fraction,
                s.back_contact_fraction,
                pt.impact.as_str(),
                pt.impact_paper.as_str(),
                pt.motion_description,
                pt.clusters,
                pt.diverged.is_some()
            )?;
        }
        Ok(())
    })?;
    write_atomic(&dir.join("bifurcation.csv"), |w| {
        writeln!(
            w,
            "{name},revolution,t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta"
        )?;
        for pt in points.iter().filter(|p| p.diverged.is_none()) {
            for (i, s) in pt.poincare.iter().enumerate() {
                writeln!(
                    w,
                    "{},{i},{},{},{},{},{},{},{},{},{},{}",
                    num(pt.value),
                    num(s.t),
                    num(s.q[0]),
                    num(s.q[1]),
                    num(s.q[2]),
                    num(s.q[3]),
                    num(s.v[0]),
                    num(s.v[1]),
                    num(s.v[2]),
                    num(s.v[3]),
                    num(s.delta)
                )?;
            }
        }
        Ok(())
    })?;
    for sig in &spec.waterfall_signals {
        let file = dir.join(format!("waterfall_{}.csv", sig.name()));
        write_atomic(&file, |w| {
            writeln!(w, "{name},frequency_hz,order_fr,amplitude_{}", sig.unit())?;
            for pt in points.iter().filter(|p| p.diverged.is_none()) {
                if let Some((_, sp)) = pt.spectra.iter().find(|(s, _)| s == sig) {
                    for (k, amp) in sp.amplitude.iter().enumerate().skip(1) {
                        let f = sp.frequency(k);
                        writeln!(
                            w,
                            "{},{},{},{}",
                            num(pt.value),
                            num(f),
                            num(f / pt.f_r),
                            num(*amp)
                        )?;
                    }
                }
            }
            Ok(())
        })?;
    }
    let meta = serde_json::json!({
        "spec": spec,
        "impact_definition": crate::analysis::IMPACT_DEFINITION_NOTE,
        "poincare_section": "once per driving-gear revolution 2*pi/omega1",
        "version": env!("CARGO_PKG_VERSION"),
    });
    let text = serde_json::to_string_pretty(&meta).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("sweep.json"), |w| w.write_all(text.as_bytes()))?;
    Ok(())
}
