//! Stepping without an end time (the live simulation).

use super::*;

/// One case on the time grid t = t0 + k·dt, advanced in chunks by any of the three methods
/// for as long as the caller likes: the live simulation's interface (a run that lasts as long
/// as somebody watches has no t_end). The fixed-step methods step on the grid; the adaptive
/// method takes its own steps, locates the contact events, and hands its dense output at the
/// grid points asked for.
pub struct GridStepper<M: NewmarkModel> {
    model: M,
    dt: f64,
    t0: f64,
    /// Grid index of the current state.
    k: u64,
    bound: f64,
    state: State,
    kind: GridKind,
}

enum GridKind {
    Newmark(Box<Newmark>),
    Rk4(Rk4),
    Adaptive(Dopri5),
}

impl<M: NewmarkModel> GridStepper<M> {
    /// From `state` (its t is the grid origin) on the grid of `settings.dt` [s];
    /// `max_step_s` bounds the adaptive method's steps (the fixed-step methods ignore it).
    pub fn new(
        model: M,
        settings: &IntegratorSettings,
        state: &State,
        max_step_s: f64,
    ) -> GridStepper<M> {
        let dt = settings.dt;
        let scales = *model.scales();
        let kind = match settings.method {
            Method::Newmark => GridKind::Newmark(Box::new(Newmark::new(&model, dt, state))),
            Method::Rk4 => GridKind::Rk4(Rk4 { dt }),
            Method::Adaptive => GridKind::Adaptive(Dopri5::new(
                settings.rtol,
                scales.length_m,
                scales.rb_m,
                scales.mesh_mode_rad_s,
                max_step_s,
            )),
        };
        GridStepper {
            model,
            dt,
            t0: state.t,
            k: 0,
            bound: scales.divergence_bound_m,
            state: *state,
            kind,
        }
    }

    pub fn method(&self) -> Method {
        match self.kind {
            GridKind::Newmark(_) => Method::Newmark,
            GridKind::Rk4(_) => Method::Rk4,
            GridKind::Adaptive(_) => Method::Adaptive,
        }
    }

    /// Grid index of the current state (steps since the origin).
    pub fn index(&self) -> u64 {
        self.k
    }

    pub fn state(&self) -> State {
        match &self.kind {
            GridKind::Newmark(n) => n.state(),
            _ => self.state,
        }
    }

    /// Advances `n` grid steps, handing the sample at every grid index k (of those passed,
    /// k in index()+1 ..= index()+n) for which `wanted(k)` holds to `observe(k, sample)`.
    /// Stops at a divergence (non-finite state, |δ| beyond [`divergence_bound`]).
    pub fn advance(
        &mut self,
        n: u64,
        stats: &mut RunStats,
        wanted: &dyn Fn(u64) -> bool,
        observe: &mut dyn FnMut(u64, &Sample),
    ) -> Result<(), Divergence> {
        if n == 0 {
            return Ok(());
        }
        let (k_start, dt, t0, bound) = (self.k, self.dt, self.t0, self.bound);
        match &mut self.kind {
            GridKind::Newmark(nm) => {
                for k in k_start + 1..=k_start + n {
                    let s = nm.step(stats);
                    self.k = k;
                    check(s.t, &s, bound)?;
                    if wanted(k) {
                        observe(k, &s);
                    }
                }
            }
            GridKind::Rk4(rk4) => {
                for k in k_start + 1..=k_start + n {
                    let e = rk4.step(&self.model, &mut self.state, stats);
                    // Exact time grid (no accumulated round-off in t).
                    self.state.t = t0 + k as f64 * dt;
                    self.k = k;
                    let s = Sample::from_eval(self.state.t, self.state.q, self.state.v, &e);
                    check(s.t, &s, bound)?;
                    if wanted(k) {
                        observe(k, &s);
                    }
                }
            }
            GridKind::Adaptive(solver) => {
                let k_end = k_start + n;
                let mut ks = (k_start + 1..=k_end).filter(|&k| wanted(k));
                let mut next_k = ks.next();
                let mut times = std::iter::from_fn(|| {
                    let k = next_k?;
                    next_k = ks.next();
                    Some(t0 + k as f64 * dt)
                });
                let mut hand = |s: &Sample| observe(((s.t - t0) / dt).round() as u64, s);
                let t_end = t0 + k_end as f64 * dt;
                let result = solver.integrate(
                    &self.model,
                    &mut self.state,
                    t_end,
                    &mut times,
                    bound,
                    stats,
                    &mut hand,
                );
                // On a divergence `integrate` leaves the state at the chunk's start.
                result?;
                self.k = k_end;
            }
        }
        Ok(())
    }
}
