//! One stretch of the Newmark flow, with or without its derivative, and what happens at the
//! mesh on the way (δ's extremes, its first harmonic, the contact changes).

use super::dense::Dense;
use super::PeriodicError;
use crate::kernel::NewmarkModel;
use crate::lyapunov::{tangent_coordinates, GearTangent, LyapunovError, TangentSystem};
use crate::solver::{Newmark, RunStats, Sample, State};
use serde::Serialize;

/// The shooting unknowns: the moving coordinates and velocities of (q, q̇), each divided by
/// its scale (see [`crate::lyapunov::tangent_coordinates`]). Frozen coordinates are 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinates {
    /// Indices into (q, q̇) (0..4: q, 4..8: q̇).
    pub index: Vec<usize>,
    /// Scale of each of the 8 entries of (q, q̇).
    pub scale: [f64; 8],
}

impl Coordinates {
    pub fn of<M: crate::model::GearDynamics + ?Sized>(model: &M) -> Coordinates {
        let (q_scale, v_scale, live) = tangent_coordinates(model);
        let mut scale = [0.0; 8];
        scale[..4].copy_from_slice(&q_scale);
        scale[4..].copy_from_slice(&v_scale);
        Coordinates {
            index: (0..8).filter(|&i| live[i % 4]).collect(),
            scale,
        }
    }

    pub fn dim(&self) -> usize {
        self.index.len()
    }

    /// The scaled unknowns of a state.
    pub fn pack(&self, s: &State) -> Vec<f64> {
        self.index
            .iter()
            .map(|&i| {
                let x = if i < 4 { s.q[i] } else { s.v[i - 4] };
                x / self.scale[i]
            })
            .collect()
    }

    /// The state at time `t` [s] of scaled unknowns `x` (frozen coordinates 0).
    pub fn unpack(&self, x: &[f64], t: f64) -> State {
        let mut s = State {
            t,
            ..State::default()
        };
        for (&i, &xi) in self.index.iter().zip(x) {
            if i < 4 {
                s.q[i] = xi * self.scale[i];
            } else {
                s.v[i - 4] = xi * self.scale[i];
            }
        }
        s
    }

    /// The trajectory CSV's name of entry i of (q, q̇).
    pub fn name(i: usize) -> &'static str {
        [
            "y1", "theta1", "y2", "theta2", "dy1", "dtheta1", "dy2", "dtheta2",
        ][i]
    }
}

/// A change of contact at the mesh, in the order met along the orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactEventKind {
    /// δ falls through +b: the driving flanks part.
    Separation,
    /// δ rises through +b: the driving flanks meet again (an impact).
    Recontact,
    /// δ falls through −b: the back flanks hit.
    BackFlankHit,
    /// δ rises through −b: the back flanks part.
    BackFlankRelease,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactEvent {
    pub kind: ContactEventKind,
    /// Time from the start of the period [s] (linear between the steps that bracket it).
    pub t_s: f64,
    /// The same as a fraction of the period.
    pub phase: f64,
}

/// What δ does along a stretch: extremes, sums for the mean, RMS and one Fourier coefficient,
/// and the contact changes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshTrack {
    pub delta_min: f64,
    pub delta_max: f64,
    pub sum: f64,
    pub sum_sq: f64,
    /// Σ δ_k cos(ω t_k), Σ δ_k sin(ω t_k) at the main forcing frequency.
    pub cos_sum: f64,
    pub sin_sum: f64,
    pub samples: usize,
    pub events: Vec<ContactEvent>,
    /// δ and t of the first and last samples (to close the loop of a period).
    pub first: Option<(f64, f64)>,
    pub last: Option<(f64, f64)>,
}

impl MeshTrack {
    fn new() -> MeshTrack {
        MeshTrack {
            delta_min: f64::INFINITY,
            delta_max: f64::NEG_INFINITY,
            ..MeshTrack::default()
        }
    }

    fn add(&mut self, s: &Sample, b: f64, omega_main: f64) {
        let d = s.delta;
        self.delta_min = self.delta_min.min(d);
        self.delta_max = self.delta_max.max(d);
        self.sum += d;
        self.sum_sq += d * d;
        let (sin, cos) = (omega_main * s.t).sin_cos();
        self.cos_sum += d * cos;
        self.sin_sum += d * sin;
        self.samples += 1;
        if let Some((d0, t0)) = self.last {
            crossings(d0, t0, d, s.t, b, &mut self.events);
        } else {
            self.first = Some((d, s.t));
        }
        self.last = Some((d, s.t));
    }

    /// The stretches of a period in order, joined, with the loop closed from the last sample
    /// back to the first; event phases over `period_s` from `t_start`.
    pub fn join(parts: &[MeshTrack], b: f64, t_start: f64, period_s: f64) -> MeshTrack {
        let mut out = MeshTrack::new();
        let mut prev: Option<(f64, f64)> = None;
        for p in parts {
            out.delta_min = out.delta_min.min(p.delta_min);
            out.delta_max = out.delta_max.max(p.delta_max);
            out.sum += p.sum;
            out.sum_sq += p.sum_sq;
            out.cos_sum += p.cos_sum;
            out.sin_sum += p.sin_sum;
            out.samples += p.samples;
            if let (Some((d0, t0)), Some((d1, t1))) = (prev, p.first) {
                crossings(d0, t0, d1, t1, b, &mut out.events);
            }
            out.events.extend(p.events.iter().copied());
            if out.first.is_none() {
                out.first = p.first;
            }
            prev = p.last.or(prev);
        }
        out.last = prev;
        // The loop: the last sample to the first one a period later.
        if let (Some((d0, t0)), Some((d1, t1))) = (out.last, out.first) {
            crossings(d0, t0, d1, t1 + period_s, b, &mut out.events);
        }
        for e in &mut out.events {
            e.t_s = (e.t_s - t_start).rem_euclid(period_s);
            e.phase = e.t_s / period_s;
        }
        out.events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        out
    }

    pub fn mean(&self) -> f64 {
        self.sum / self.samples.max(1) as f64
    }

    /// RMS of δ about its mean.
    pub fn rms_about_mean(&self) -> f64 {
        let n = self.samples.max(1) as f64;
        (self.sum_sq / n - self.mean().powi(2)).max(0.0).sqrt()
    }

    /// Amplitude of δ's component at the main forcing frequency (whole periods of it).
    pub fn first_harmonic(&self) -> f64 {
        2.0 * self.cos_sum.hypot(self.sin_sum) / self.samples.max(1) as f64
    }

    /// (separations, back-flank hits) in the stretch.
    pub fn signature(&self) -> (usize, usize) {
        let count = |k| self.events.iter().filter(|e| e.kind == k).count();
        (
            count(ContactEventKind::Separation),
            count(ContactEventKind::BackFlankHit),
        )
    }
}

/// The contact changes between (t0, δ0) and (t1, δ1) (none without backlash: the Duffing
/// oscillator's spring acts on both sides of 0 alike).
fn crossings(d0: f64, t0: f64, d1: f64, t1: f64, b: f64, out: &mut Vec<ContactEvent>) {
    if !(b > 0.0) {
        return;
    }
    let at = |level: f64| t0 + (t1 - t0) * (level - d0) / (d1 - d0);
    let mut push = |kind, t_s| {
        out.push(ContactEvent {
            kind,
            t_s,
            phase: 0.0,
        })
    };
    if d0 > b && d1 <= b {
        push(ContactEventKind::Separation, at(b));
    }
    if d0 <= b && d1 > b {
        push(ContactEventKind::Recontact, at(b));
    }
    if d0 >= -b && d1 < -b {
        push(ContactEventKind::BackFlankHit, at(-b));
    }
    if d0 < -b && d1 >= -b {
        push(ContactEventKind::BackFlankRelease, at(-b));
    }
}

/// One stretch of the flow: its end (scaled), its Jacobian (scaled; None when not asked for),
/// ∫ tr(∂f/∂q̇) dt over it, and the mesh's track.
#[derive(Debug, Clone)]
pub struct SegmentFlow {
    pub end: Vec<f64>,
    pub jacobian: Option<Dense>,
    pub integral_of_trace: f64,
    /// ln|det| of the Jacobian, from its QR factors along the way (NaN without it).
    pub ln_abs_det: f64,
    pub track: MeshTrack,
}

/// Steps between re-orthonormalisations of the tangent columns.
const REORTHONORMALISE_EVERY: usize = 32;

/// Modified Gram–Schmidt on the columns `v` (in place, orthonormal after): returns R with
/// v_before = v_after · R.
fn gram_schmidt(v: &mut [Vec<f64>]) -> Dense {
    let n = v.len();
    let mut r = Dense::zeros(n, n);
    for j in 0..n {
        for i in 0..j {
            let d: f64 = v[i].iter().zip(&v[j]).map(|(a, b)| a * b).sum();
            r[(i, j)] = d;
            let (head, tail) = v.split_at_mut(j);
            for (x, y) in tail[0].iter_mut().zip(&head[i]) {
                *x -= d * y;
            }
        }
        let norm = v[j].iter().map(|x| x * x).sum::<f64>().sqrt();
        r[(j, j)] = norm;
        if norm > 0.0 {
            for x in &mut v[j] {
                *x /= norm;
            }
        }
    }
    r
}

/// What every stretch of one orbit's flow shares.
#[derive(Debug, Clone, Copy)]
pub struct FlowSettings {
    pub dt_s: f64,
    pub backlash_m: f64,
    /// The frequency whose amplitude of δ is reported [rad/s] (the mesh frequency).
    pub omega_main: f64,
    /// Where |δ| is past this, the run has diverged [m].
    pub divergence_bound_m: f64,
}

/// Steps `steps` steps of `dt_s` from scaled state `x0` at time `t0_s` (t = t0 + k·dt exactly),
/// carrying the identity's columns through the tangent Newmark map when `with_jacobian`.
pub fn flow_segment<M: NewmarkModel + Clone>(
    model: &M,
    coords: &Coordinates,
    x0: &[f64],
    t0_s: f64,
    steps: usize,
    settings: &FlowSettings,
    with_jacobian: bool,
) -> Result<SegmentFlow, PeriodicError> {
    let start = coords.unpack(x0, t0_s);
    let n = coords.dim();
    let mut track = MeshTrack::new();
    let (b, w) = (settings.backlash_m, settings.omega_main);
    let diverged = |s: &Sample| {
        !(s.delta.abs() <= settings.divergence_bound_m)
            || !s.q.iter().chain(&s.v).all(|x| x.is_finite())
    };
    if with_jacobian {
        let mut sys =
            GearTangent::new(model.clone(), settings.dt_s, &start, true).map_err(|e| match e {
                LyapunovError::Diverged { t } => PeriodicError::Diverged { t_s: t },
                other => PeriodicError::Unsupported(other.to_string()),
            })?;
        let mut tangents: Vec<Vec<f64>> = (0..n)
            .map(|j| (0..n).map(|i| f64::from(u8::from(i == j))).collect())
            .collect();
        let mut trace = 0.0;
        // Φ = Q R with the columns re-orthonormalised every few steps and the triangles
        // multiplied up: ln|det Φ| = Σ ln|R_ii| stays exact where Φ is near singular (a long,
        // strongly damped period), and Φ itself is as good as the unmodified columns.
        let mut r_total = Dense::identity(n);
        let mut ln_abs_det = 0.0;
        for k in 0..steps {
            trace += sys.step(&mut tangents).map_err(|e| match e {
                LyapunovError::Diverged { t } => PeriodicError::Diverged { t_s: t },
                other => PeriodicError::Unsupported(other.to_string()),
            })?;
            if let Some(s) = sys.sample() {
                track.add(&s, b, w);
            }
            if (k + 1) % REORTHONORMALISE_EVERY == 0 || k + 1 == steps {
                let r = gram_schmidt(&mut tangents);
                for i in 0..n {
                    ln_abs_det += r[(i, i)].abs().ln();
                }
                r_total = r.mul(&r_total);
            }
        }
        let mut q = Dense::zeros(n, n);
        for (j, t) in tangents.iter().enumerate() {
            q.set_column(j, t);
        }
        Ok(SegmentFlow {
            end: coords.pack(&sys.state()),
            jacobian: Some(q.mul(&r_total)),
            integral_of_trace: trace,
            ln_abs_det,
            track,
        })
    } else {
        let mut stepper = Newmark::new(model, settings.dt_s, &start);
        let mut stats = RunStats::default();
        for _ in 0..steps {
            let s = stepper.step(&mut stats);
            if diverged(&s) {
                return Err(PeriodicError::Diverged { t_s: s.t });
            }
            track.add(&s, b, w);
        }
        Ok(SegmentFlow {
            end: coords.pack(&stepper.state()),
            jacobian: None,
            integral_of_trace: f64::NAN,
            ln_abs_det: f64::NAN,
            track,
        })
    }
}

/// The first step of each of `segments` stretches of a period of `steps` steps, and the end.
pub fn segment_bounds(steps: usize, segments: usize) -> Vec<usize> {
    let m = segments.clamp(1, steps.max(1));
    (0..=m).map(|j| j * steps / m).collect()
}
