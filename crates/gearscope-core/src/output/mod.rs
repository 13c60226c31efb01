//! What gearscope writes: trajectory rows and a sweep's files (through [`crate::files`], so
//! nothing is half-written or mixed).

pub mod map_table;

use crate::files::{FileError, OutputSet};
use crate::sweep::{SweepPoint, SweepSpec};
use std::io::Write;

/// Formats a float for CSV: shortest representation that round-trips.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

/// Header of the trajectory CSV (`gearscope simulate --out`, the app's trajectory export).
pub const TRAJECTORY_HEADER: &str = "t,y1,theta1,y2,theta2,dy1,dtheta1,dy2,dtheta2,delta,Fm";

/// Rows a mesh period 2π/(z1·ω) of a trajectory written without `--every`: every mesh
/// harmonic to the 16th is resolved, at a fraction of every step's size.
pub const TRAJECTORY_ROWS_PER_MESH_PERIOD: f64 = 32.0;

/// The default decimation of a fixed-step trajectory: every n-th step, so that a mesh period
/// holds at least [`TRAJECTORY_ROWS_PER_MESH_PERIOD`] rows (1 when the step is that coarse).
pub fn default_trajectory_every(z1: u32, omega_rad_s: f64, dt_s: f64) -> u64 {
    let mesh_period_s = std::f64::consts::TAU / (f64::from(z1.max(1)) * omega_rad_s);
    let n = (mesh_period_s / (dt_s * TRAJECTORY_ROWS_PER_MESH_PERIOD)).floor();
    if n.is_finite() && n >= 1.0 {
        n.min(1e9) as u64
    } else {
        1
    }
}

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

/// Whether every value of a trajectory row is finite: a trajectory stops before the first
/// row that is not (no `inf` or `NaN` is ever written as a result).
pub fn trajectory_row_finite(s: &crate::solver::Sample) -> bool {
    trajectory_columns(s).iter().all(|x| x.is_finite())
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
        // Non-finite values never reach a trajectory: the writers stop before such a row
        // ([`trajectory_row_finite`]); ryu would write them as NaN/inf.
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
    let spectra = sweep_spectra(spec, points);
    write_sweep_tables(
        set,
        spec,
        &tables,
        spectra.as_deref(),
        &sweep_diverged(points),
    )
}

/// One point's full spectra for [`SPECTRA_ARROW`]: bins 1.. of each waterfall signal, in
/// the order of `spec.waterfall_signals` (empty for a diverged point).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PointSpectra {
    pub value: f64,
    /// Driving-gear rotation frequency [Hz] (for the order column).
    pub f_r: f64,
    /// Bin spacing [Hz].
    pub df: f64,
    #[serde(with = "f32_exact")]
    pub amplitudes: Vec<Vec<f32>>,
}

/// f32 values through JSON (a sweep shard's part) as the f64 they equal: serde_json reads an
/// f32 through an f64, and the shortest f32 text can round twice on that way; the f64 text of
/// the same value reads back to it exactly.
mod f32_exact {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[Vec<f32>], s: S) -> Result<S::Ok, S::Error> {
        let wide: Vec<Vec<f64>> = v
            .iter()
            .map(|a| a.iter().map(|&x| f64::from(x)).collect())
            .collect();
        wide.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f32>>, D::Error> {
        let wide = Vec::<Vec<f64>>::deserialize(d)?;
        // Exact: each value is an f32 widened.
        Ok(wide
            .into_iter()
            .map(|a| a.into_iter().map(|x| x as f32).collect())
            .collect())
    }
}

/// Every point's full spectra when the spec asks for them (`full_spectra`), else None.
pub fn sweep_spectra(spec: &SweepSpec, points: &[SweepPoint]) -> Option<Vec<PointSpectra>> {
    if !spec.full_spectra {
        return None;
    }
    Some(
        points
            .iter()
            .map(|pt| {
                let mut df = 0.0;
                let amplitudes = if pt.diverged.is_some() {
                    Vec::new()
                } else {
                    spec.waterfall_signals
                        .iter()
                        .filter_map(|sig| pt.spectra.iter().find(|(s, _)| s == sig))
                        .map(|(_, sp)| {
                            df = sp.df;
                            sp.amplitude.iter().skip(1).map(|&a| a as f32).collect()
                        })
                        .collect()
                };
                PointSpectra {
                    value: pt.value,
                    f_r: pt.f_r,
                    df,
                    amplitudes,
                }
            })
            .collect(),
    )
}

/// Writes the full spectra as one Arrow IPC file (pandas `read_feather`, polars
/// `read_ipc`, Julia Arrow.jl, MATLAB `featherread`): one row a (point, bin), columns the
/// swept key (f64, as in points.csv), `frequency_hz` and `order_fr` (f32) and one f32
/// amplitude column a signal. f32 keeps 7 digits, more than a spectrum's own accuracy.
pub fn write_spectra_arrow(
    w: &mut dyn Write,
    spec: &SweepSpec,
    blocks: &[PointSpectra],
) -> std::io::Result<()> {
    use arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let arrow_err = |e: arrow_schema::ArrowError| std::io::Error::other(e.to_string());
    let rows: usize = blocks
        .iter()
        .map(|b| b.amplitudes.first().map_or(0, Vec::len))
        .sum();
    let mut key = Vec::with_capacity(rows);
    let mut freq = Vec::with_capacity(rows);
    let mut order = Vec::with_capacity(rows);
    let mut amps: Vec<Vec<f32>> = vec![Vec::with_capacity(rows); spec.waterfall_signals.len()];
    for b in blocks {
        let Some(first) = b.amplitudes.first() else {
            continue;
        };
        if b.amplitudes.len() != amps.len() || b.amplitudes.iter().any(|a| a.len() != first.len()) {
            return Err(std::io::Error::other(format!(
                "point {}: its spectra do not match the sweep's signals",
                b.value
            )));
        }
        for k in 0..first.len() {
            let f = (k + 1) as f64 * b.df;
            key.push(b.value);
            freq.push(f as f32);
            order.push((f / b.f_r) as f32);
        }
        for (col, a) in amps.iter_mut().zip(&b.amplitudes) {
            col.extend_from_slice(a);
        }
    }
    let mut fields = vec![
        Field::new(&spec.param, DataType::Float64, false),
        Field::new("frequency_hz", DataType::Float32, false),
        Field::new("order_fr", DataType::Float32, false),
    ];
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(Float64Array::from(key)),
        Arc::new(Float32Array::from(freq)),
        Arc::new(Float32Array::from(order)),
    ];
    for (sig, col) in spec.waterfall_signals.iter().zip(amps) {
        fields.push(Field::new(
            format!("amplitude_{}_{}", sig.name(), sig.unit()),
            DataType::Float32,
            false,
        ));
        columns.push(Arc::new(Float32Array::from(col)));
    }
    let schema = Arc::new(
        Schema::new(fields).with_metadata(
            [
                ("gearscope.key".to_string(), spec.param.clone()),
                (
                    "gearscope.amplitude".to_string(),
                    "single-sided amplitude 2|X_k|/N of the steady window".to_string(),
                ),
            ]
            .into_iter()
            .collect::<std::collections::HashMap<String, String>>(),
        ),
    );
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(arrow_err)?;
    let mut writer = arrow_ipc::writer::FileWriter::try_new(w, &schema).map_err(arrow_err)?;
    writer.write(&batch).map_err(arrow_err)?;
    writer.finish().map_err(arrow_err)
}

/// The sweep's files from its tables (one block a point, in point order) and its diverged
/// points: the bytes [`write_sweep`] writes, however the points were computed.
pub fn write_sweep_tables(
    mut set: OutputSet,
    spec: &SweepSpec,
    tables: &[SweepTable],
    spectra: Option<&[PointSpectra]>,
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
    if let Some(blocks) = spectra {
        set.write(SPECTRA_ARROW, |w| write_spectra_arrow(w, spec, blocks))?;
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
    // The oscillators' coordinate is x = δ/b (b = 1 in their units), named as the field does.
    let x = if spec.model.is_reduced() {
        "x"
    } else {
        "delta"
    };
    let header = format!(
        "{name}{},f_r,f_m,b,dt,{x}_max,{x}_min,{x}_mean,{x}_rms,{x}_a1,separated_fraction,back_contact_fraction,impact,impact_paper,section_motion,poincare_clusters,lle,lle_uncertainty,motion,period,diverged",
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
    if !spec.waterfall_signals.is_empty() {
        let blocks = blocks_of(&|w, pt| waterfall_rows(w, spec, pt))?;
        let mut header = format!("{name},frequency_hz");
        for sig in &spec.waterfall_signals {
            header.push_str(&format!(",amplitude_{}_{}", sig.name(), sig.unit()));
        }
        tables.push(SweepTable {
            name: WATERFALL_CSV.into(),
            header,
            blocks,
        });
    }
    Ok(tables)
}

/// The sweep's waterfall table: one row a (point, frequency bin), a column a signal.
pub const WATERFALL_CSV: &str = "waterfall.csv";

/// The full spectra of a sweep, in Arrow IPC (`--full-spectra`).
pub const SPECTRA_ARROW: &str = "spectra.arrow";

/// Mesh orders a waterfall shows: of the sweep's top speed for an ω sweep (the figure's frequency
/// axis is common to every slice), of the point's own f_m otherwise.
pub const WATERFALL_PLOT_MESH_ORDERS_OMEGA: f64 = 1.3;
pub const WATERFALL_PLOT_MESH_ORDERS_OTHER: f64 = 3.0;

/// The highest frequency the waterfall figure plots for this point [Hz]: what `waterfall.csv`
/// keeps (the full spectra go to [`SPECTRA_ARROW`]). It depends on the spec and the point only,
/// so every shard of a sweep crops alike.
pub fn waterfall_plot_f_max_hz(spec: &SweepSpec, pt: &SweepPoint) -> f64 {
    if spec.param == crate::sweep::OMEGA && pt.omega != 0.0 {
        let top = spec.from.abs().max(spec.to.abs());
        WATERFALL_PLOT_MESH_ORDERS_OMEGA * pt.f_m * top / pt.omega.abs()
    } else {
        WATERFALL_PLOT_MESH_ORDERS_OTHER * pt.f_m
    }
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
        return writeln!(w, ",,,,,,,,,,,,,,,,true");
    }
    let s = &pt.stats;
    let (lle, lle_u) = match &pt.lyapunov {
        Some(Ok(l)) => (num(l.exponents_per_s[0]), num(l.uncertainty_per_s[0])),
        _ => (String::new(), String::new()),
    };
    writeln!(
        w,
        ",{},{},{},{},{},{},{},{},{},{},{},{lle},{lle_u},{},{},false",
        num(s.delta_max),
        num(s.delta_min),
        num(s.delta_mean),
        num(s.delta_rms),
        num(pt.delta_amplitude_fm),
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

fn waterfall_rows(w: &mut dyn Write, spec: &SweepSpec, pt: &SweepPoint) -> std::io::Result<()> {
    if pt.diverged.is_some() {
        return Ok(());
    }
    let spectra: Vec<&crate::analysis::Spectrum> = spec
        .waterfall_signals
        .iter()
        .filter_map(|sig| pt.spectra.iter().find(|(s, _)| s == sig).map(|(_, sp)| sp))
        .collect();
    let Some(first) = spectra.first() else {
        return Ok(());
    };
    if spectra.len() != spec.waterfall_signals.len() {
        return Err(std::io::Error::other(format!(
            "point {}: a waterfall signal has no spectrum",
            pt.value
        )));
    }
    let f_max = waterfall_plot_f_max_hz(spec, pt);
    // The key as the shortest text that round-trips (it joins points.csv's rows), the
    // frequency to 0.01 Hz (bins are ≥ 2 Hz apart), amplitudes to 4 significant digits.
    // Formatted by hand: `{:.3e}` through `fmt` cost ~200 ns a number, most of the sweep's
    // output time.
    let mut key = ryu::Buffer::new();
    let key = key.format(pt.value).as_bytes().to_vec();
    let bins = first.amplitude.len();
    let mut line = Vec::with_capacity(128);
    for k in 1..bins {
        let f = first.frequency(k);
        if f > f_max {
            break;
        }
        line.clear();
        line.extend_from_slice(&key);
        line.push(b',');
        push_hundredths(&mut line, f);
        for sp in &spectra {
            line.push(b',');
            push_sci4(&mut line, sp.amplitude.get(k).copied().unwrap_or(f64::NAN));
        }
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

fn push_digits(out: &mut Vec<u8>, mut n: u64) {
    let mut tmp = [0u8; 20];
    let mut i = tmp.len();
    loop {
        i -= 1;
        tmp[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&tmp[i..]);
}

/// `x` ≥ 0 to two decimals, as `{:.2}` writes it (other values through `fmt`).
pub fn push_hundredths(out: &mut Vec<u8>, x: f64) {
    let n = (x * 100.0).round();
    if !(0.0..1e15).contains(&n) || x < 0.0 {
        out.extend_from_slice(format!("{x:.2}").as_bytes());
        return;
    }
    let n = n as u64;
    push_digits(out, n / 100);
    out.push(b'.');
    out.push(b'0' + (n / 10 % 10) as u8);
    out.push(b'0' + (n % 10) as u8);
}

/// `x` to four significant digits in the form `{:.3e}` writes (`3.497e-21`, `0.000e0`).
pub fn push_sci4(out: &mut Vec<u8>, x: f64) {
    if !x.is_finite() || x == 0.0 {
        out.extend_from_slice(format!("{x:.3e}").as_bytes());
        return;
    }
    if x < 0.0 {
        out.push(b'-');
    }
    let a = x.abs();
    let mut e = a.log10().floor() as i32;
    // Mantissa digits 1000..=9999 (the scaling by a power of ten is within an ulp or two,
    // which moves the fourth digit only at an exact half).
    let mut m = (a / 10f64.powi(e - 3)).round();
    if m >= 10_000.0 {
        e += 1;
        m = (a / 10f64.powi(e - 3)).round();
    } else if m < 1000.0 {
        e -= 1;
        m = (a / 10f64.powi(e - 3)).round();
    }
    let m = m as u64;
    out.push(b'0' + (m / 1000) as u8);
    out.push(b'.');
    out.push(b'0' + (m / 100 % 10) as u8);
    out.push(b'0' + (m / 10 % 10) as u8);
    out.push(b'0' + (m % 10) as u8);
    out.push(b'e');
    if e < 0 {
        out.push(b'-');
    }
    push_digits(out, e.unsigned_abs() as u64);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sci4(v: f64) -> String {
        let mut out = Vec::new();
        push_sci4(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    fn hundredths(v: f64) -> String {
        let mut out = Vec::new();
        push_hundredths(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    /// The hand formatters write what `fmt` writes, over the magnitudes a spectrum holds
    /// (exact halves aside, which `fmt` rounds from the exact decimal expansion).
    #[test]
    fn hand_formatting_matches_fmt() {
        let mut x = 1.234_567e-25_f64;
        let mut checked = 0;
        while x < 1e6 {
            for v in [x, -x, x * 1.000_49, x * 9.999_6, x * 9.999_4] {
                assert_eq!(sci4(v), format!("{v:.3e}"), "{v}");
                if v >= 0.0 {
                    assert_eq!(hundredths(v), format!("{v:.2}"), "{v}");
                }
                checked += 1;
            }
            x *= 1.377;
        }
        assert!(checked > 500);
        for v in [
            0.0,
            1.0,
            10.0,
            1e-300,
            9.9996,
            99996.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert_eq!(sci4(v), format!("{v:.3e}"), "{v}");
        }
    }
}
