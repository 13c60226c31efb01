//! Classic fourth-order Runge–Kutta with a fixed step.

use super::*;

/// Classic fourth-order Runge–Kutta with a fixed step.
#[derive(Debug, Clone)]
pub struct Rk4 {
    pub dt: f64,
}

impl Rk4 {
    pub fn step<M: GearDynamics + ?Sized>(
        &mut self,
        model: &M,
        s: &mut State,
        stats: &mut RunStats,
    ) -> Evaluation {
        let h = self.dt;
        let add = |x: &[f64; 4], k: &[f64; 4], f: f64| {
            [
                x[0] + f * k[0],
                x[1] + f * k[1],
                x[2] + f * k[2],
                x[3] + f * k[3],
            ]
        };
        let k1 = model.evaluate_at(s.t, &s.q, &s.v, None).accel;
        let k1q = s.v;
        let q2 = add(&s.q, &k1q, 0.5 * h);
        let v2 = add(&s.v, &k1, 0.5 * h);
        let k2 = model.evaluate_at(s.t + 0.5 * h, &q2, &v2, None).accel;
        let q3 = add(&s.q, &v2, 0.5 * h);
        let v3 = add(&s.v, &k2, 0.5 * h);
        let k3 = model.evaluate_at(s.t + 0.5 * h, &q3, &v3, None).accel;
        let q4 = add(&s.q, &v3, h);
        let v4 = add(&s.v, &k3, h);
        let k4 = model.evaluate_at(s.t + h, &q4, &v4, None).accel;
        for i in 0..4 {
            s.q[i] += h / 6.0 * (k1q[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            s.v[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        s.t += h;
        stats.steps += 1;
        stats.evaluations += 5;
        model.evaluate_at(s.t, &s.q, &s.v, None)
    }
}
