//! Presets: the settings of the paper's figures, one click each.

use super::state::*;
use gearscope_core::params::{Params, BACKLASH, ERROR_AMPLITUDE, OMEGA};

/// One of the paper's figure settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    pub name: &'static str,
    pub omega: f64,
    pub b: f64,
    pub er: f64,
    pub sweep: SweepSettings,
}

/// The settings of the paper's figures (defaults b = 5e-5 m, e_r = 2.5e-5 m; the b and e_r
/// sweeps at 2000 rad/s as the headless figures).
pub fn presets() -> Vec<Preset> {
    let d = Params::default_set();
    let (b, er) = (d.mesh.b, d.mesh.er);
    let sweep = |param, from, to| SweepSettings {
        param,
        from,
        to,
        ..SweepSettings::default()
    };
    // Each sweep with the figures (name, ω, b, e_r) that go with it, in the paper's order.
    let figures = [
        (
            sweep(&OMEGA, 200.0, 6000.0),
            vec![
                ("Fig. 2 validation (ω = 2000)", 2000.0, b, er),
                ("Fig. 3–4 ω sweep", 2000.0, b, er),
                ("Fig. 5a ω = 850", 850.0, b, er),
                ("Fig. 5b ω = 3850", 3850.0, b, er),
                ("Fig. 5c ω = 4500", 4500.0, b, er),
                ("Fig. 5d ω = 6000", 6000.0, b, er),
            ],
        ),
        (
            sweep(&BACKLASH, 2e-5, 1e-4),
            vec![
                ("Fig. 6–7 b sweep (ω = 2000)", 2000.0, b, er),
                ("Fig. 8a b = 3e-5", 2000.0, 3e-5, er),
                ("Fig. 8b b = 5.3e-5", 2000.0, 5.3e-5, er),
                ("Fig. 8c b = 7.5e-5", 2000.0, 7.5e-5, er),
                ("Fig. 8d b = 1e-4", 2000.0, 1e-4, er),
            ],
        ),
        (
            sweep(&ERROR_AMPLITUDE, 0.0, 5.1e-5),
            vec![
                ("Fig. 9–10 e_r sweep (ω = 2000)", 2000.0, b, er),
                ("Fig. 11a e_r = 0", 2000.0, b, 0.0),
                ("Fig. 11b e_r = 1.05e-5", 2000.0, b, 1.05e-5),
                ("Fig. 11c e_r = 2.5e-5", 2000.0, b, 2.5e-5),
                ("Fig. 11d e_r = 5.1e-5", 2000.0, b, 5.1e-5),
            ],
        ),
    ];
    figures
        .into_iter()
        .flat_map(|(sweep, rows)| {
            rows.into_iter().map(move |(name, omega, b, er)| Preset {
                name,
                omega,
                b,
                er,
                sweep: sweep.clone(),
            })
        })
        .collect()
}

impl AppState {
    /// Applies a preset (validated; nothing changes on error). The paper's settings are the
    /// gear pair's: from a reduced set, the gear pair kept aside (or the default) comes back.
    pub fn apply_preset(&mut self, p: &Preset) -> Result<(), StateError> {
        let mut next = self.clone();
        if next.params.reduced.is_some() {
            let gear = next.gear_settings().params;
            next.use_params(gear);
        }
        next.set_slider(&OMEGA, p.omega)?;
        next.set_slider(&BACKLASH, p.b)?;
        next.set_slider(&ERROR_AMPLITUDE, p.er)?;
        next.sweep = p.sweep.clone();
        *self = next;
        Ok(())
    }
}
