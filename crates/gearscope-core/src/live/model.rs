//! The live run's model: the 4-DOF gear pair, or a reduced set's oscillator, behind one type
//! (an enum, so the stepper and the tangent map stay monomorphic).

use crate::kernel::{ModelLanes, NewmarkModel};
use crate::model::{
    Angles, Contact, Evaluation, Excitation, Forcing, GearDynamics, Jacobian,
    LateralTorsionalModel, ModelScales, OscillatorModel,
};
use crate::params::Params;

/// The model of a live run, chosen by its parameter set: the 4-DOF gear pair, or a reduced
/// set's oscillator (`p.reduced` is Some). Every method is the wrapped model's.
#[derive(Debug, Clone)]
pub enum LiveModel {
    Gear(LateralTorsionalModel),
    Oscillator(OscillatorModel),
}

impl LiveModel {
    /// The model of `p` at speed `omega` (Ω for a reduced set) driven by `forcing`.
    pub fn new(p: &Params, omega: f64, forcing: Forcing) -> LiveModel {
        if p.reduced.is_some() {
            LiveModel::Oscillator(OscillatorModel::new(p, omega).with_forcing(forcing))
        } else {
            LiveModel::Gear(LateralTorsionalModel::new(p, omega).with_forcing(forcing))
        }
    }
}

/// `$body` with `$m` bound to the wrapped model, whichever it is.
macro_rules! with_model {
    ($self:expr, $m:ident => $body:expr) => {
        match $self {
            LiveModel::Gear($m) => $body,
            LiveModel::Oscillator($m) => $body,
        }
    };
}

impl GearDynamics for LiveModel {
    fn forcing(&self) -> &Forcing {
        with_model!(self, m => m.forcing())
    }
    fn backlash(&self) -> f64 {
        with_model!(self, m => m.backlash())
    }
    #[inline]
    fn evaluate(
        &self,
        ex: &Excitation,
        ang: &Angles,
        q: &[f64; 4],
        v: &[f64; 4],
        branch: Option<Contact>,
    ) -> Evaluation {
        with_model!(self, m => m.evaluate(ex, ang, q, v, branch))
    }
    #[inline]
    fn mesh_deflection(&self, ex: &Excitation, ang: &Angles, q: &[f64; 4]) -> f64 {
        with_model!(self, m => m.mesh_deflection(ex, ang, q))
    }
    fn scales(&self) -> &ModelScales {
        with_model!(self, m => m.scales())
    }
    fn jacobian(&self, t: f64, q: &[f64; 4], v: &[f64; 4], branch: Option<Contact>) -> Jacobian {
        with_model!(self, m => m.jacobian(t, q, v, branch))
    }
    fn has_lateral(&self) -> bool {
        with_model!(self, m => m.has_lateral())
    }
    fn live_coordinates(&self) -> [bool; 4] {
        with_model!(self, m => m.live_coordinates())
    }
    fn omega1(&self) -> f64 {
        with_model!(self, m => m.omega1())
    }
    fn omega2(&self) -> f64 {
        with_model!(self, m => m.omega2())
    }
    fn evaluate_at(
        &self,
        t: f64,
        q: &[f64; 4],
        v: &[f64; 4],
        branch: Option<Contact>,
    ) -> Evaluation {
        with_model!(self, m => m.evaluate_at(t, q, v, branch))
    }
    fn delta_at(&self, t: f64, q: &[f64; 4]) -> f64 {
        with_model!(self, m => m.delta_at(t, q))
    }
}

impl NewmarkModel for LiveModel {
    fn kernel_constants(&self) -> ModelLanes<1> {
        with_model!(self, m => m.kernel_constants())
    }
}
