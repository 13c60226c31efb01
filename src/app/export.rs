//! CSV text of the app's exports (the PNGs go through the figure renderer). A reduced
//! model's have the same columns in its own units, which their first line says.

use super::live::{Snapshot, WaterfallRow};
use gearscope_core::output::{num, trajectory_row, trajectory_row_finite, TRAJECTORY_HEADER};
use std::fmt::Write;

/// The current trajectory (the last common period of analysis samples).
pub fn trajectory_csv(s: &Snapshot) -> String {
    let mut out = if s.params.reduced.is_some() {
        format!(
            "# t is the time since the last parameter change in units of 1/omega_n (tau); \
             delta is the oscillator's x = delta/b\n{TRAJECTORY_HEADER}\n"
        )
    } else {
        format!("# t is the time since the last parameter change [s]\n{TRAJECTORY_HEADER}\n")
    };
    // Up to the last finite row: no inf or NaN is written as a result.
    for x in s.trace.iter().take_while(|x| trajectory_row_finite(x)) {
        let _ = writeln!(out, "{}", trajectory_row(x));
    }
    out
}

/// The steady-window spectrum of δ (empty body while settling).
pub fn spectrum_csv(s: &Snapshot) -> String {
    if s.params.reduced.is_some() {
        // The same columns: frequencies in cycles per unit τ, amplitudes of x.
        let mut out = format!(
            "# Omega = {}, frequencies in cycles per unit tau (1/omega_n), amplitudes of x = delta/b, window = {} forcing periods\nfrequency_hz,order_fr,amplitude_m\n",
            s.omega, s.window_common_periods
        );
        append_spectrum(&mut out, s);
        return out;
    }
    let mut out = format!(
        "# omega = {} rad/s, f_r = {} Hz, f_m = {} Hz, window = {} Tc\nfrequency_hz,order_fr,amplitude_m\n",
        s.omega, s.f_r, s.f_m, s.window_common_periods
    );
    append_spectrum(&mut out, s);
    out
}

/// The spectrum's rows (none while settling).
fn append_spectrum(out: &mut String, s: &Snapshot) {
    if let Some(sp) = &s.spectrum {
        for (k, a) in sp.amplitude.iter().enumerate() {
            let f = sp.frequency(k);
            let _ = writeln!(out, "{},{},{}", num(f), num(f / s.f_r), num(*a));
        }
    }
}

/// Every row of the live waterfall, bin by bin.
pub fn waterfall_csv(rows: &[WaterfallRow]) -> String {
    let mut out = String::new();
    if rows.iter().any(|r| r.reduced.is_some()) {
        out.push_str(
            "# reduced model: omega is Omega, frequencies in cycles per unit tau (1/omega_n), amplitudes of x = delta/b\n",
        );
    }
    out.push_str("row,omega,b,er,frequency_hz,amplitude_m\n");
    for (i, r) in rows.iter().enumerate() {
        for (k, a) in r.amplitude.iter().enumerate().skip(1) {
            let _ = writeln!(
                out,
                "{i},{},{},{},{},{}",
                num(r.omega),
                num(r.b),
                num(r.er),
                num(k as f64 * r.df),
                num(*a)
            );
        }
    }
    out
}
