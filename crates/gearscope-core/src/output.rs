//! What gearscope writes: trajectory rows and a sweep's files (through [`crate::files`], so
//! nothing is half-written or mixed).

use crate::files::{FileError, OutputSet};
use crate::sweep::{SweepPoint, SweepSpec};
use std::io::Write;

/// Formats a float for CSV: shortest representation that round-trips.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

/// Header of the trajectory CSV (`gearscope simulate --out`, the app's trajectory export).
pub const TRAJECTORY_HEADER: &str = "t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta,Fm";

/// A sample's values in the column order of [`TRAJECTORY_HEADER`].
fn trajectory_columns(s: &crate::solver::Sample) -> [f64; 11] {
    [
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
    ]
}

/// Writes one trajectory CSV row with its newline: the shortest decimal that round-trips, per
/// column (ryu), and no allocation, so a trajectory of 10^8 rows streams at disk speed.
pub fn write_trajectory_row(w: &mut dyn Write, s: &crate::solver::Sample) -> std::io::Result<()> {
    let cols = trajectory_columns(s);
    let mut line = [0u8; 11 * 26];
    let mut n = 0;
    let mut buf = ryu::Buffer::new();
    for (i, x) in cols.iter().enumerate() {
        if i > 0 {
            line[n] = b',';
            n += 1;
        }
        // Non-finite values never reach a trajectory (a diverged run stops before them);
        // ryu writes them as NaN/inf all the same.
        let text = buf.format(*x).as_bytes();
        line[n..n + text.len()].copy_from_slice(text);
        n += text.len();
    }
    line[n] = b'\n';
    w.write_all(&line[..=n])
}

/// One trajectory CSV row (no newline) in the column order of [`TRAJECTORY_HEADER`].
pub fn trajectory_row(s: &crate::solver::Sample) -> String {
    let cols = trajectory_columns(s);
    cols.map(num).join(",")
}

/// One file of a sweep's set: its name, its header line and each point's rows (in point
/// order; a point without rows in this file has an empty block).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepTable {
    pub name: String,
    pub header: String,
    pub blocks: Vec<String>,
}

/// Writes a sweep's files as one [`OutputSet`] (open it with [`OutputSet::create`] before the
/// sweep runs, so a second writer is refused at once): points.csv, bifurcation.csv,
/// waterfall_<signal>.csv, and last sweep.json (the spec and every file with its size and
/// checksum). A diverged point is a row with `diverged = true` and empty statistics; it has no
/// Poincaré or spectrum rows.
pub fn write_sweep(
    set: OutputSet,
    spec: &SweepSpec,
    points: &[SweepPoint],
) -> Result<(), FileError> {
    let tables = sweep_tables(spec, points).map_err(|e| FileError::Io {
        action: "formatting",
        path: set.target().display().to_string(),
        reason: e.to_string(),
    })?;
    write_sweep_tables(set, spec, &tables, &sweep_diverged(points))
}

/// The sweep's files from its tables (one block a point, in point order) and its diverged
/// points: the bytes [`write_sweep`] writes, however the points were computed.
pub fn write_sweep_tables(
    mut set: OutputSet,
    spec: &SweepSpec,
    tables: &[SweepTable],
    diverged: &[serde_json::Value],
) -> Result<(), FileError> {
    let points = tables.first().map_or(0, |t| t.blocks.len());
    for t in tables {
        set.write(&t.name, |w| {
            writeln!(w, "{}", t.header)?;
            for b in &t.blocks {
                w.write_all(b.as_bytes())?;
            }
            Ok(())
        })?;
    }
    let meta = serde_json::json!({
        "spec": spec,
        "points": points,
        "diverged": diverged,
        "impact_definition": crate::analysis::IMPACT_DEFINITION_NOTE,
        "poincare_section": "once per driving-gear revolution 2*pi/omega1",
        "version": env!("CARGO_PKG_VERSION"),
    });
    set.commit(meta)
}

/// The diverged points of a sweep as sweep.json lists them.
pub fn sweep_diverged(points: &[SweepPoint]) -> Vec<serde_json::Value> {
    points
        .iter()
        .filter_map(|p| {
            p.diverged
                .as_ref()
                .map(|d| serde_json::json!({ "value": p.value, "reason": d }))
        })
        .collect()
}

/// The tables of a sweep's files, one block of rows a point.
pub fn sweep_tables(spec: &SweepSpec, points: &[SweepPoint]) -> std::io::Result<Vec<SweepTable>> {
    let name = &spec.param;
    // The swept key names the first column; ω follows unless it is the swept one.
    let omega_column = name != crate::sweep::OMEGA;
    use rayon::prelude::*;
    // Each point's rows on any thread (the blocks are independent), collected in order.
    let blocks_of = |f: &(dyn Fn(&mut Vec<u8>, &SweepPoint) -> std::io::Result<()> + Sync)| {
        points
            .par_iter()
            .map(|pt| {
                let mut w = Vec::new();
                f(&mut w, pt)?;
                String::from_utf8(w).map_err(|e| std::io::Error::other(e.to_string()))
            })
            .collect::<std::io::Result<Vec<String>>>()
    };
    let mut tables = Vec::new();
    let header = format!(
        "{name}{},f_r,f_m,b,dt,delta_max,delta_min,delta_mean,delta_rms,separated_fraction,back_contact_fraction,impact,impact_paper,section_motion,poincare_clusters,lle,lle_uncertainty,motion,period,diverged",
        if omega_column { ",omega" } else { "" }
    );
    let blocks = blocks_of(&|w, pt| points_row(w, pt, omega_column))?;
    tables.push(SweepTable {
        name: "points.csv".into(),
        header,
        blocks,
    });
    let blocks = blocks_of(&|w, pt| bifurcation_rows(w, pt))?;
    tables.push(SweepTable {
        name: "bifurcation.csv".into(),
        header: format!("{name},revolution,t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta"),
        blocks,
    });
    for sig in &spec.waterfall_signals {
        let blocks = blocks_of(&|w, pt| waterfall_rows(w, pt, *sig))?;
        tables.push(SweepTable {
            name: format!("waterfall_{}.csv", sig.name()),
            header: format!("{name},frequency_hz,order_fr,amplitude_{}", sig.unit()),
            blocks,
        });
    }
    Ok(tables)
}

fn points_row(w: &mut dyn Write, pt: &SweepPoint, omega_column: bool) -> std::io::Result<()> {
    write!(w, "{}", num(pt.value))?;
    if omega_column {
        write!(w, ",{}", num(pt.omega))?;
    }
    write!(
        w,
        ",{},{},{},{}",
        num(pt.f_r),
        num(pt.f_m),
        num(pt.b),
        num(pt.dt)
    )?;
    if pt.diverged.is_some() {
        // No numbers for a run that blew up: the statistics are empty, not 0 or ±inf.
        return writeln!(w, ",,,,,,,,,,,,,,,true");
    }
    let s = &pt.stats;
    let (lle, lle_u) = match &pt.lyapunov {
        Some(Ok(l)) => (num(l.exponents_per_s[0]), num(l.uncertainty_per_s[0])),
        _ => (String::new(), String::new()),
    };
    writeln!(
        w,
        ",{},{},{},{},{},{},{},{},{},{},{lle},{lle_u},{},{},false",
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
        pt.motion_class.name(),
        pt.motion_class
            .period()
            .map_or(String::new(), |p| p.to_string()),
    )
}

fn bifurcation_rows(w: &mut dyn Write, pt: &SweepPoint) -> std::io::Result<()> {
    if pt.diverged.is_some() {
        return Ok(());
    }
    // `{:e}` written straight into the buffer: the text of `num`, without a String a number.
    for (i, s) in pt.poincare.iter().enumerate() {
        writeln!(
            w,
            "{:e},{i},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            pt.value, s.t, s.q[0], s.q[1], s.q[2], s.q[3], s.v[0], s.v[1], s.v[2], s.v[3], s.delta
        )?;
    }
    Ok(())
}

fn waterfall_rows(
    w: &mut dyn Write,
    pt: &SweepPoint,
    sig: crate::sim::Signal,
) -> std::io::Result<()> {
    if pt.diverged.is_some() {
        return Ok(());
    }
    if let Some((_, sp)) = pt.spectra.iter().find(|(s, _)| *s == sig) {
        for (k, amp) in sp.amplitude.iter().enumerate().skip(1) {
            let f = sp.frequency(k);
            writeln!(w, "{:e},{:e},{:e},{:e}", pt.value, f, f / pt.f_r, *amp)?;
        }
    }
    Ok(())
}
