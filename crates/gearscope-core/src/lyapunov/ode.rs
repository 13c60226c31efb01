//! Smooth flows: RK4 on the state and its variational equation together.

use super::*;

/// A smooth flow y' = f(t, y) with its Jacobian ∂f/∂y (row-major), stepped by classic RK4 on
/// the state and the variational equation together.
pub struct OdeTangent<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    pub f: F,
    pub jacobian: J,
    pub y: Vec<f64>,
    pub t: f64,
    pub dt: f64,
}

impl<F, J> OdeTangent<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    /// d/dt of (y, V): f(t, y) and J(t, y)·V for every column V; also tr J.
    fn rates(&self, t: f64, y: &[f64], v: &[Vec<f64>], dy: &mut [f64], dv: &mut [Vec<f64>]) -> f64 {
        let n = y.len();
        (self.f)(t, y, dy);
        let mut jac = vec![0.0; n * n];
        (self.jacobian)(t, y, &mut jac);
        for (col, out) in v.iter().zip(dv.iter_mut()) {
            for i in 0..n {
                out[i] = (0..n).map(|j| jac[i * n + j] * col[j]).sum();
            }
        }
        (0..n).map(|i| jac[i * n + i]).sum()
    }
}

impl<F, J> TangentSystem for OdeTangent<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    fn dim(&self) -> usize {
        self.y.len()
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn step(&mut self, tangents: &mut [Vec<f64>]) -> Result<f64, LyapunovError> {
        let (n, h, t) = (self.y.len(), self.dt, self.t);
        let m = tangents.len();
        let zeros = || (vec![0.0; n], vec![vec![0.0; n]; m]);
        let shifted = |y: &[f64], v: &[Vec<f64>], dy: &[f64], dv: &[Vec<f64>], c: f64| {
            let ys: Vec<f64> = y.iter().zip(dy).map(|(a, b)| a + c * b).collect();
            let vs: Vec<Vec<f64>> = v
                .iter()
                .zip(dv)
                .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x + c * y).collect())
                .collect();
            (ys, vs)
        };
        let (mut k1, mut l1) = zeros();
        let d1 = self.rates(t, &self.y, tangents, &mut k1, &mut l1);
        let (y2, v2) = shifted(&self.y, tangents, &k1, &l1, 0.5 * h);
        let (mut k2, mut l2) = zeros();
        let d2 = self.rates(t + 0.5 * h, &y2, &v2, &mut k2, &mut l2);
        let (y3, v3) = shifted(&self.y, tangents, &k2, &l2, 0.5 * h);
        let (mut k3, mut l3) = zeros();
        let d3 = self.rates(t + 0.5 * h, &y3, &v3, &mut k3, &mut l3);
        let (y4, v4) = shifted(&self.y, tangents, &k3, &l3, h);
        let (mut k4, mut l4) = zeros();
        let d4 = self.rates(t + h, &y4, &v4, &mut k4, &mut l4);
        for i in 0..n {
            self.y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        for (c, v) in tangents.iter_mut().enumerate() {
            for i in 0..n {
                v[i] += h / 6.0 * (l1[c][i] + 2.0 * l2[c][i] + 2.0 * l3[c][i] + l4[c][i]);
            }
        }
        self.t += h;
        if !self.y.iter().all(|x| x.is_finite()) {
            return Err(LyapunovError::Diverged { t: self.t });
        }
        // Simpson's rule for ∫ tr J dt over the step.
        Ok(h / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4))
    }
}
