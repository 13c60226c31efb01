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
    let om = || sweep(&OMEGA, 200.0, 6000.0);
    let mut v = vec![
        Preset {
            name: "Fig. 2 validation (ω = 2000)",
            omega: 2000.0,
            b,
            er,
            sweep: om(),
        },
        Preset {
            name: "Fig. 3–4 ω sweep",
            omega: 2000.0,
            b,
            er,
            sweep: om(),
        },
    ];
    for w in [850.0, 3850.0, 4500.0, 6000.0] {
        v.push(Preset {
            name: match w as u32 {
                850 => "Fig. 5a ω = 850",
                3850 => "Fig. 5b ω = 3850",
                4500 => "Fig. 5c ω = 4500",
                _ => "Fig. 5d ω = 6000",
            },
            omega: w,
            b,
            er,
            sweep: om(),
        });
    }
    v.push(Preset {
        name: "Fig. 6–7 b sweep (ω = 2000)",
        omega: 2000.0,
        b,
        er,
        sweep: sweep(&BACKLASH, 2e-5, 1e-4),
    });
    for (name, bb) in [
        ("Fig. 8a b = 3e-5", 3e-5),
        ("Fig. 8b b = 5.3e-5", 5.3e-5),
        ("Fig. 8c b = 7.5e-5", 7.5e-5),
        ("Fig. 8d b = 1e-4", 1e-4),
    ] {
        v.push(Preset {
            name,
            omega: 2000.0,
            b: bb,
            er,
            sweep: sweep(&BACKLASH, 2e-5, 1e-4),
        });
    }
    v.push(Preset {
        name: "Fig. 9–10 e_r sweep (ω = 2000)",
        omega: 2000.0,
        b,
        er,
        sweep: sweep(&ERROR_AMPLITUDE, 0.0, 5.1e-5),
    });
    for (name, e) in [
        ("Fig. 11a e_r = 0", 0.0),
        ("Fig. 11b e_r = 1.05e-5", 1.05e-5),
        ("Fig. 11c e_r = 2.5e-5", 2.5e-5),
        ("Fig. 11d e_r = 5.1e-5", 5.1e-5),
    ] {
        v.push(Preset {
            name,
            omega: 2000.0,
            b,
            er: e,
            sweep: sweep(&ERROR_AMPLITUDE, 0.0, 5.1e-5),
        });
    }
    v
}

impl AppState {
    /// Applies a preset (validated; nothing changes on error).
    pub fn apply_preset(&mut self, p: &Preset) -> Result<(), StateError> {
        let mut next = self.clone();
        next.set_slider(&OMEGA, p.omega)?;
        next.set_slider(&BACKLASH, p.b)?;
        next.set_slider(&ERROR_AMPLITUDE, p.er)?;
        next.sweep = p.sweep.clone();
        *self = next;
        Ok(())
    }
}
