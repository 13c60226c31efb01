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

/// Writes a sweep's files as one [`OutputSet`] (open it with [`OutputSet::create`] before the
/// sweep runs, so a second writer is refused at once): points.csv, bifurcation.csv,
/// waterfall_<signal>.csv, and last sweep.json (the spec and every file with its size and
/// checksum). A diverged point is a row with `diverged = true` and empty statistics; it has no
/// Poincaré or spectrum rows.
pub fn write_sweep(
    mut set: OutputSet,
    spec: &SweepSpec,
    points: &[SweepPoint],
) -> Result<(), FileError> {
    let name = &spec.param;
    // The swept key names the first column; ω follows unless it is the swept one.
    let omega_column = name != crate::sweep::OMEGA;
    set.write("points.csv", |w| {
        writeln!(
            w,
            "{name}{},f_r,f_m,b,dt,delta_max,delta_min,delta_mean,delta_rms,separated_fraction,back_contact_fraction,impact,impact_paper,section_motion,poincare_clusters,lle,lle_uncertainty,motion,period,diverged",
            if omega_column { ",omega" } else { "" }
        )?;
        for pt in points {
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
                writeln!(w, ",,,,,,,,,,,,,,,true")?;
                continue;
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
                pt.motion_class.period().map_or(String::new(), |p| p.to_string()),
            )?;
        }
        Ok(())
    })?;
    set.write("bifurcation.csv", |w| {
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
        set.write(&format!("waterfall_{}.csv", sig.name()), |w| {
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
    let diverged: Vec<serde_json::Value> = points
        .iter()
        .filter_map(|p| {
            p.diverged
                .as_ref()
                .map(|d| serde_json::json!({ "value": p.value, "reason": d }))
        })
        .collect();
    let meta = serde_json::json!({
        "spec": spec,
        "points": points.len(),
        "diverged": diverged,
        "impact_definition": crate::analysis::IMPACT_DEFINITION_NOTE,
        "poincare_section": "once per driving-gear revolution 2*pi/omega1",
        "version": env!("CARGO_PKG_VERSION"),
    });
    set.commit(meta)
}
