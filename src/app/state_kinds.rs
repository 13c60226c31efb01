//! The two kinds of parameter set the window runs: the gear pair, and a reduced model
//! (`[sdof]`, `[duffing]`), each with its own speed (ω [rad/s] or Ω), step (s or τ = ω_n t)
//! and sweep. Switching kind brings the other kind's settings; the gear pair's are kept aside
//! meanwhile and are what the window-state file remembers.

use super::state::*;
use gearscope_core::live::model_kind;
use gearscope_core::params::Params;

/// The settings that belong to the gear pair's parameter set, kept aside while the window
/// runs a reduced model and remembered in its place.
#[derive(Debug, Clone, PartialEq)]
pub struct GearSettings {
    pub params: Params,
    pub omega: f64,
    pub dt_s: f64,
    pub sweep: SweepSettings,
}

impl SweepSettings {
    /// The default sweep of a parameter set: the gear pair's ω sweep, or a reduced model's Ω
    /// over its slider range.
    pub fn for_params(p: &Params) -> SweepSettings {
        let speed = speed_quantity(p);
        match (p.reduced, speed.span) {
            (Some(_), Some(span)) => SweepSettings {
                param: speed,
                from: span.min,
                to: span.max,
                ..SweepSettings::default()
            },
            _ => SweepSettings::default(),
        }
    }
}

impl AppState {
    /// Takes a new parameter set (a file opened, a built-in set). One of the other kind (a
    /// reduced model after the gear pair, or back) brings its own speed, step and sweep: a
    /// reduced model starts at Ω = 1 with its model's step for the top of the Ω slider
    /// ([`REDUCED_DT_RANGE`] bounds it), and the gear pair's settings are
    /// kept aside until a gear pair's set comes back (they are not applied to a reduced set,
    /// and are what is remembered meanwhile).
    pub fn use_params(&mut self, p: Params) {
        match (self.params.reduced.is_some(), p.reduced.is_some()) {
            (false, true) => {
                let gear = std::mem::replace(&mut self.params, p);
                self.stashed_gear = Some(Box::new(GearSettings {
                    params: gear,
                    omega: self.omega,
                    dt_s: self.dt_s,
                    sweep: self.sweep.clone(),
                }));
                let kind = model_kind(&self.params);
                self.omega = kind.default_omega();
                // The model's step at the top of the Ω slider: fine enough wherever the slider
                // or an Ω sweep goes (the gear pair's 2.5e-7 s is its own at every speed).
                let top = speed_quantity(&self.params)
                    .span
                    .map_or(self.omega, |s| s.max.max(self.omega));
                self.dt_s = kind.default_dt(top);
                self.sweep = SweepSettings::for_params(&self.params);
            }
            (true, false) => {
                let gear = self.gear_settings();
                self.stashed_gear = None;
                self.params = p;
                self.omega = gear.omega;
                self.dt_s = gear.dt_s;
                self.sweep = gear.sweep;
            }
            _ => {
                self.params = p;
                // sdof ↔ duffing: the swept quantity must be one of the new sliders.
                if !sliders(&self.params).contains(&self.sweep.param) {
                    self.sweep = SweepSettings::for_params(&self.params);
                }
            }
        }
    }

    /// The gear pair's settings: the current ones, or, while a reduced set runs, those kept
    /// aside (the defaults where there are none).
    pub fn gear_settings(&self) -> GearSettings {
        if self.params.reduced.is_none() {
            return GearSettings {
                params: self.params.clone(),
                omega: self.omega,
                dt_s: self.dt_s,
                sweep: self.sweep.clone(),
            };
        }
        match &self.stashed_gear {
            Some(g) => (**g).clone(),
            None => {
                let d = AppState::default();
                GearSettings {
                    params: d.params,
                    omega: d.omega,
                    dt_s: d.dt_s,
                    sweep: d.sweep,
                }
            }
        }
    }

    /// The state as the window-state file keeps it: a reduced set is never remembered, the
    /// gear pair's settings are in its place (everything else as it is).
    pub fn remembered(&self) -> AppState {
        let gear = self.gear_settings();
        AppState {
            params: gear.params,
            omega: gear.omega,
            dt_s: gear.dt_s,
            sweep: gear.sweep,
            stashed_gear: None,
            ..self.clone()
        }
    }
}
