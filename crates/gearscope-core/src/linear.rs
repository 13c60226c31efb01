//! The linear limit (ρ = 0, teeth in contact): static equilibrium, natural modes and the exact
//! harmonic steady state. Used by `gearscope modes` and as the analytical reference of tests.

use crate::model::{Forcing, Mat4};
use crate::params::Params;
use rustfft::num_complex::Complex64 as C64;
use serde::Serialize;

/// Line-of-action vector w0 = ∂δ/∂q at ρ = 0.
pub fn w0(p: &Params) -> [f64; 4] {
    [1.0, p.gear.rb1, -1.0, -p.gear.rb2]
}

/// Mass, damping and stiffness matrices of the linear model in contact.
pub fn matrices(p: &Params) -> (Mat4, Mat4, Mat4) {
    let w = w0(p);
    let m = [p.gear.m1, p.gear.j1, p.gear.m2, p.gear.j2];
    let kd = [p.support.ks1, p.support.kt1, p.support.ks2, p.support.kt2];
    let cd = [p.support.cs1, p.support.ct1, p.support.cs2, p.support.ct2];
    let mut mm = [[0.0; 4]; 4];
    let mut cc = [[0.0; 4]; 4];
    let mut kk = [[0.0; 4]; 4];
    for i in 0..4 {
        mm[i][i] = m[i];
        for j in 0..4 {
            let d = if i == j { 1.0 } else { 0.0 };
            cc[i][j] = cd[i] * d + p.mesh.cm * w[i] * w[j];
            kk[i][j] = kd[i] * d + p.mesh.km * w[i] * w[j];
        }
    }
    (mm, cc, kk)
}

/// Solves A x = b for a complex 4×4 system (Gaussian elimination, partial pivoting).
pub fn solve_complex(a: [[C64; 4]; 4], b: [C64; 4]) -> [C64; 4] {
    let mut a = a;
    let mut b = b;
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm()))
            .unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        for i in col + 1..4 {
            let f = a[i][col] / a[col][col];
            for j in col..4 {
                let t = a[col][j];
                a[i][j] -= f * t;
            }
            let t = b[col];
            b[i] -= f * t;
        }
    }
    let mut x = [C64::new(0.0, 0.0); 4];
    for i in (0..4).rev() {
        let mut s = b[i];
        for j in i + 1..4 {
            s -= a[i][j] * x[j];
        }
        x[i] = s / a[i][i];
    }
    x
}

/// Gaussian elimination with partial pivoting of one matrix, kept for many right-hand sides
/// (a zero pivot leaves its unknown 0).
pub(crate) struct Lu4 {
    /// The eliminated (upper triangular) matrix.
    upper: Mat4,
    /// Row swapped into place at each column, and the multipliers f of each row below it.
    pivot: [usize; 4],
    factor: [[f64; 4]; 4],
}

impl Lu4 {
    pub(crate) fn new(mut m: Mat4) -> Lu4 {
        let mut pivot = [0; 4];
        let mut factor = [[0.0; 4]; 4];
        for c in 0..4 {
            let p = (c..4)
                .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
                .unwrap_or(c);
            m.swap(c, p);
            pivot[c] = p;
            let d = m[c][c];
            if d == 0.0 {
                continue;
            }
            for i in c + 1..4 {
                let f = m[i][c] / d;
                factor[c][i] = f;
                for j in c..4 {
                    m[i][j] -= f * m[c][j];
                }
            }
        }
        Lu4 {
            upper: m,
            pivot,
            factor,
        }
    }

    pub(crate) fn solve(&self, mut r: [f64; 4]) -> [f64; 4] {
        let m = &self.upper;
        for c in 0..4 {
            r.swap(c, self.pivot[c]);
            if m[c][c] == 0.0 {
                continue;
            }
            for i in c + 1..4 {
                r[i] -= self.factor[c][i] * r[c];
            }
        }
        let mut x = [0.0; 4];
        for c in (0..4).rev() {
            let s: f64 = (c + 1..4).map(|j| m[c][j] * x[j]).sum();
            x[c] = if m[c][c] != 0.0 {
                (r[c] - s) / m[c][c]
            } else {
                0.0
            };
        }
        x
    }
}

fn solve_real(a: Mat4, b: [f64; 4]) -> [f64; 4] {
    let ac = a.map(|r| r.map(|x| C64::new(x, 0.0)));
    solve_complex(ac, b.map(|x| C64::new(x, 0.0))).map(|z| z.re)
}

/// Static equilibrium in drive-flank contact (ρ = 0, mean torques, gravity, mean error e0).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct StaticState {
    pub q: [f64; 4],
    pub delta: f64,
    /// Static mesh force k_m (δ − b) [N].
    pub mesh_force: f64,
}

pub fn static_equilibrium(p: &Params) -> StaticState {
    let (_, _, k) = matrices(p);
    let w = w0(p);
    let g = p.load.g;
    let shift = p.mesh.km * (p.mesh.b + p.mesh.e0);
    let f = [
        -p.gear.m1 * g + shift * w[0],
        p.load.tdm + shift * w[1],
        -p.gear.m2 * g + shift * w[2],
        -p.load.tlm + shift * w[3],
    ];
    let q = solve_real(k, f);
    let delta = (0..4).map(|i| w[i] * q[i]).sum::<f64>() - p.mesh.e0;
    StaticState {
        q,
        delta,
        mesh_force: p.mesh.km * (delta - p.mesh.b),
    }
}

/// One harmonic of the exact steady state: q(t) contribution Re[amp · e^{iΩt}].
#[derive(Debug, Clone, Copy)]
pub struct Harmonic {
    /// Ω [rad/s].
    pub omega: f64,
    pub q: [C64; 4],
}

/// Exact steady state of the linear limit (b = 0 and ρ = 0 make the model linear):
/// X(t) = K⁻¹F0 + Σ_k Re[(K − Ω_k² M + iΩ_k C)⁻¹ F̂_k e^{iΩ_k t}].
#[derive(Debug, Clone)]
pub struct LinearSteadyState {
    pub mean: [f64; 4],
    pub harmonics: Vec<Harmonic>,
    pub w: [f64; 4],
    pub forcing: Forcing,
}

impl LinearSteadyState {
    /// Valid for b = 0, ρ1 = ρ2 = 0 and gravity at O (checked by the caller's parameters).
    pub fn new(p: &Params, omega1: f64) -> LinearSteadyState {
        let (m, c, k) = matrices(p);
        let w = w0(p);
        let f = Forcing::new(p, omega1);
        let g = p.load.g;
        let f0 = [
            -p.gear.m1 * g + p.mesh.km * p.mesh.e0 * w[0],
            p.load.tdm + p.mesh.km * p.mesh.e0 * w[1],
            -p.gear.m2 * g + p.mesh.km * p.mesh.e0 * w[2],
            -p.load.tlm + p.mesh.km * p.mesh.e0 * w[3],
        ];
        let mean = solve_real(k, f0);
        let i = C64::new(0.0, 1.0);
        // sin(Ωt + φ) = Re[−i e^{iφ} e^{iΩt}].
        let phasor = |amp: f64, phase: f64| -i * C64::from_polar(amp, phase);
        let e_hat = phasor(p.mesh.er, p.mesh.phie);
        let mut forces: Vec<(f64, [C64; 4])> = Vec::new();
        let om_e = f.omega_mesh;
        let fe = (C64::new(p.mesh.km, 0.0) + i * om_e * p.mesh.cm) * e_hat;
        forces.push((om_e, w.map(|wi| fe * wi)));
        let z = C64::new(0.0, 0.0);
        forces.push((f.omega1, [z, phasor(p.load.tdr, p.load.phid), z, z]));
        forces.push((f.omega2, [z, z, z, -phasor(p.load.tlr, p.load.phil)]));
        let harmonics = forces
            .into_iter()
            .map(|(om, fh)| {
                let mut a = [[C64::new(0.0, 0.0); 4]; 4];
                for r in 0..4 {
                    for s in 0..4 {
                        a[r][s] = C64::new(k[r][s] - om * om * m[r][s], om * c[r][s]);
                    }
                }
                Harmonic {
                    omega: om,
                    q: solve_complex(a, fh),
                }
            })
            .collect();
        LinearSteadyState {
            mean,
            harmonics,
            w,
            forcing: f,
        }
    }

    /// Positions and velocities at time t.
    pub fn state(&self, t: f64) -> ([f64; 4], [f64; 4]) {
        let mut q = self.mean;
        let mut v = [0.0; 4];
        for h in &self.harmonics {
            let e = C64::from_polar(1.0, h.omega * t);
            for j in 0..4 {
                let z = h.q[j] * e;
                q[j] += z.re;
                v[j] += (z * C64::new(0.0, h.omega)).re;
            }
        }
        (q, v)
    }

    /// Complex amplitude of δ = w·q − e at the mesh frequency: |·| is the amplitude at f_m.
    pub fn delta_mesh_amplitude(&self, er: f64, phie: f64) -> f64 {
        let h = &self.harmonics[0];
        let e_hat = -C64::new(0.0, 1.0) * C64::from_polar(er, phie);
        let d: C64 = (0..4).map(|j| h.q[j] * self.w[j]).sum::<C64>() - e_hat;
        d.norm()
    }
}

/// A natural mode of the linear model in contact (undamped, ρ = 0).
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Natural frequency [rad/s] and [Hz].
    pub omega: f64,
    pub hz: f64,
    /// Mode shape [y1, θ1, y2, θ2], mass-normalised then scaled so the largest
    /// line-of-action displacement (y or rb·θ) is 1.
    pub shape: [f64; 4],
    /// Driving speed ω1 [rad/s] at which the mesh order z1·ω1 meets this mode.
    pub mesh_resonance_speed: f64,
}

/// Natural modes from K φ = ω² M φ (cyclic Jacobi on M^{-1/2} K M^{-1/2}).
pub fn natural_modes(p: &Params) -> Vec<Mode> {
    let (m, _, k) = matrices(p);
    let s: [f64; 4] = std::array::from_fn(|i| 1.0 / m[i][i].sqrt());
    let mut a: Mat4 = std::array::from_fn(|i| std::array::from_fn(|j| s[i] * k[i][j] * s[j]));
    let mut v: Mat4 =
        std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    for _sweep in 0..100 {
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let diag: f64 = (0..4).map(|i| a[i][i] * a[i][i]).sum();
        if off <= 1e-30 * diag {
            break;
        }
        for pp in 0..4 {
            for qq in pp + 1..4 {
                if a[pp][qq] == 0.0 {
                    continue;
                }
                let theta = (a[qq][qq] - a[pp][pp]) / (2.0 * a[pp][qq]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let sn = t * c;
                for r in 0..4 {
                    let (arp, arq) = (a[r][pp], a[r][qq]);
                    a[r][pp] = c * arp - sn * arq;
                    a[r][qq] = sn * arp + c * arq;
                }
                for r in 0..4 {
                    let (apr, aqr) = (a[pp][r], a[qq][r]);
                    a[pp][r] = c * apr - sn * aqr;
                    a[qq][r] = sn * apr + c * aqr;
                }
                for r in 0..4 {
                    let (vrp, vrq) = (v[r][pp], v[r][qq]);
                    v[r][pp] = c * vrp - sn * vrq;
                    v[r][qq] = sn * vrp + c * vrq;
                }
            }
        }
    }
    let rb = [1.0, p.gear.rb1, 1.0, p.gear.rb2];
    let mut modes: Vec<Mode> = (0..4)
        .map(|j| {
            let lam = a[j][j].max(0.0);
            let omega = lam.sqrt();
            let mut shape: [f64; 4] = std::array::from_fn(|i| s[i] * v[i][j]);
            let big = (0..4).map(|i| shape[i] * rb[i]).fold(0.0f64, |acc, x| {
                if x.abs() > acc.abs() {
                    x
                } else {
                    acc
                }
            });
            if big != 0.0 {
                for x in shape.iter_mut() {
                    *x /= big;
                }
            }
            Mode {
                omega,
                hz: omega / (2.0 * std::f64::consts::PI),
                shape,
                mesh_resonance_speed: omega / p.gear.z1 as f64,
            }
        })
        .collect();
    modes.sort_by(|x, y| x.omega.total_cmp(&y.omega));
    modes
}
