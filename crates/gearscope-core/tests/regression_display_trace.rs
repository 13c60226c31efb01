//! Issue #11.8: at ω = 3850 rad/s the window's δ(t) view drew its 8 mesh periods from the
//! analysis samples (16 a mesh period), so impacts showed as straight segments. The live run
//! now hands out a display trace at the integration step: it must be every step, cover the
//! view's window, end at the newest sample, and be the same trajectory as the analysis samples.
use gearscope_core::live::{LiveRun, DISPLAY_MESH_PERIODS, DISPLAY_TRACE_MAX};
use gearscope_core::params::Params;
use gearscope_core::solver::{IntegratorSettings, Method};

fn check(omega: f64, steps: &[u64]) {
    let p = Params::default_set();
    let integrator = IntegratorSettings {
        method: Method::Newmark,
        dt: 2.5e-7,
        rtol: 1e-9,
    };
    let mut run = LiveRun::new(p.clone(), omega, integrator, 0);
    // Calls of several sizes: the trace must stay contiguous across them.
    for &n in steps {
        run.advance(n);
    }
    let s = run.snapshot();
    assert!(s.diverged.is_none());
    let d = &s.display_trace;
    let dt = s.integrator.dt;
    let mesh_period = std::f64::consts::TAU / omega / f64::from(p.gear.z1);
    assert!(d.len() <= DISPLAY_TRACE_MAX + 1, "{} samples", d.len());
    let spacing = d[1].t - d[0].t;
    let every = (spacing / dt).round();
    assert!(every >= 1.0, "spacing {spacing}");
    if (DISPLAY_MESH_PERIODS as f64 * mesh_period / dt) < DISPLAY_TRACE_MAX as f64 {
        assert_eq!(every, 1.0, "not every step at ω = {omega}");
    }
    for w in d.windows(2) {
        assert!(
            ((w[1].t - w[0].t) - spacing).abs() < 1e-3 * dt,
            "a gap at t = {}",
            w[0].t
        );
    }
    let span = d[d.len() - 1].t - d[0].t;
    assert!(
        span >= DISPLAY_MESH_PERIODS as f64 * mesh_period - spacing,
        "span {span} s"
    );
    let last = s.trace.last().expect("analysis samples");
    assert!(
        d[d.len() - 1].t >= last.t - 1e-12,
        "the display trace is behind the analysis"
    );
    // Where both have a sample, they are the same state.
    let mut common = 0;
    for a in s.trace.iter().rev().take(64) {
        if let Some(x) = d.iter().find(|x| (x.t - a.t).abs() < 1e-3 * dt) {
            assert_eq!(x.delta.to_bits(), a.delta.to_bits(), "t = {}", a.t);
            common += 1;
        }
    }
    assert!(common > 0, "no sample in common");
}

#[test]
fn the_delta_view_gets_every_step_at_a_high_speed() {
    check(3850.0, &[30_000, 7, 1_000, 123, 40_000, 500]);
}

#[test]
fn the_display_trace_is_thinned_to_its_cap_at_a_low_speed() {
    check(200.0, &[200_000, 3, 50_000]);
}
