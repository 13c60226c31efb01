//! `gui --bench-ui`: a scripted run that measures frame times, the response to a slider
//! change and frames during a background sweep, and reports them (the measurements are kept
//! in the session's diagnostics).

use super::session::{BenchPhase, Core};
use super::state::speed_quantity;
use super::state::ViewKind;
use super::views::FRAME_TARGET_MS;
use std::time::{Duration, Instant};

// --- bench ------------------------------------------------------------------------------------

pub(super) const BENCH_WARMUP_FRAMES: u64 = 30;
pub(super) const BENCH_RUN_FRAMES: u64 = 150;
pub(super) const BENCH_CHANGE_TIMEOUT: Duration = Duration::from_secs(10);
pub(super) const BENCH_SWEEP_TIMEOUT: Duration = Duration::from_secs(60);

pub(super) fn bench_before_frame(core: &mut Core) {
    if !core.diag.bench.enabled {
        return;
    }
    let b = &mut core.diag.bench;
    b.phase_frames += 1;
    match b.phase {
        BenchPhase::Warmup if b.phase_frames > BENCH_WARMUP_FRAMES => {
            b.phase = BenchPhase::Run;
            b.phase_frames = 0;
            b.run_started = Some((
                Instant::now(),
                core.views.slots.iter().map(|v| v.redraws).collect(),
            ));
        }
        BenchPhase::Run if b.phase_frames > BENCH_RUN_FRAMES => {
            b.phase = BenchPhase::Change;
            b.phase_frames = 0;
            if let Some((t0, before)) = b.run_started.take() {
                let s = t0.elapsed().as_secs_f64().max(1e-9);
                let visible = core.state.visible_views();
                b.run_redraw_rates = core
                    .views
                    .slots
                    .iter()
                    .zip(before)
                    .filter(|(v, _)| visible.contains(&v.kind))
                    .map(|(v, n0)| (v.kind, (v.redraws - n0) as f64 / s))
                    .collect();
            }
            // The scripted slider change: the speed (ω, or a reduced model's Ω) from its value
            // to 1.5× (within the range).
            let speed = speed_quantity(&core.state.params);
            let top = speed.span.map_or(f64::INFINITY, |s| s.max);
            let from = core.state.omega;
            let to = if from * 1.5 <= top {
                from * 1.5
            } else {
                from / 1.5
            };
            if core.state.set_slider(speed, to).is_ok() {
                core.apply_params();
            }
            core.diag.bench.change_at = Some(Instant::now());
            core.diag.bench.change_generation = core.sim.generation;
        }
        BenchPhase::Change => {
            let timed_out = b
                .change_at
                .is_some_and(|t| t.elapsed() > BENCH_CHANGE_TIMEOUT);
            if (b.steady_visible_ms.is_some() && b.first_visible_ms.is_some()) || timed_out {
                b.phase = BenchPhase::Sweep;
                b.phase_frames = 0;
                // The speed over its slider range (ω: 200 to 6000 rad/s).
                core.state.sweep = super::state::SweepSettings {
                    points: 40,
                    ..super::state::SweepSettings::for_params(&core.state.params)
                };
                core.sweep.start(&core.state);
                core.diag.bench.sweep_started = Some(Instant::now());
            }
        }
        BenchPhase::Sweep => {
            let timed_out = b
                .sweep_started
                .is_some_and(|t| t.elapsed() > BENCH_SWEEP_TIMEOUT);
            if core.sweep.job.is_none() || timed_out {
                b.sweep_s = b.sweep_started.map(|t| t.elapsed().as_secs_f64());
                b.sweep_done = core.sweep.job.as_ref().map(|j| j.progress());
                b.phase = BenchPhase::Done;
                let report = bench_report(core);
                core.diag.bench.report = Some(report);
            }
        }
        _ => {}
    }
}

pub(super) fn core_after_frame(core: &mut Core, frame_ms: f64) {
    core.diag.frame_times_ms.push(frame_ms);
    if core.diag.frame_times_ms.len() > 120 {
        core.diag.frame_times_ms.remove(0);
    }
    if !core.diag.bench.enabled {
        return;
    }
    let g = core.diag.bench.change_generation;
    let delta_view = &core.views.slots[ViewKind::Delta.index()];
    let spectrum_view = &core.views.slots[ViewKind::Spectrum.index()];
    let b = &mut core.diag.bench;
    match b.phase {
        BenchPhase::Run => b.run_frames_ms.push(frame_ms),
        BenchPhase::Change => {
            if let Some(t0) = b.change_at {
                let ms = t0.elapsed().as_secs_f64() * 1e3;
                if b.first_visible_ms.is_none() && delta_view.shown.generation == g {
                    b.first_visible_ms = Some(ms);
                }
                if b.steady_visible_ms.is_none()
                    && spectrum_view.shown.generation == g
                    && spectrum_view.shown.steady
                {
                    b.steady_visible_ms = Some(ms);
                    b.steady_sim_s = core.sim.snapshot.as_ref().map(|s| s.t_since_change_s);
                }
            }
        }
        BenchPhase::Sweep => b.sweep_frames_ms.push(frame_ms),
        _ => {}
    }
}

pub(super) fn stats_line(name: &str, v: &[f64]) -> String {
    if v.is_empty() {
        return format!("{name}: no frames");
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let pct = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    format!(
        "{name}: {} frames, mean {mean:.1} ms, median {:.1} ms, p95 {:.1} ms, max {:.1} ms, >33 ms: {}, >100 ms: {}",
        s.len(),
        pct(0.5),
        pct(0.95),
        s[s.len() - 1],
        s.iter().filter(|&&x| x > 33.0).count(),
        s.iter().filter(|&&x| x > 100.0).count()
    )
}

pub(super) fn bench_report(core: &Core) -> String {
    let b = &core.diag.bench;
    let snap = core.sim.snapshot.as_deref();
    let mut out = String::new();
    let size = core.state.layout.window_size_px;
    out.push_str(&format!(
        "gearscope gui --bench-ui (window {}×{} px, views redrawn within a {FRAME_TARGET_MS:.0} ms frame by their measured cost)\n",
        size[0],
        size[1],
    ));
    if let Some(s) = snap {
        out.push_str(&format!(
            "simulation: {:.2e} steps/s, {:.2} simulated s per wall s at ω = {:.0} rad/s\n",
            s.steps_per_s, s.realtime_ratio, s.omega
        ));
    }
    out.push_str(&stats_line(
        "frame time while the simulation runs",
        &b.run_frames_ms,
    ));
    out.push('\n');
    out.push_str(&format!(
        "view redraws per second while the simulation runs (cost per redraw): {}\n",
        b.run_redraw_rates
            .iter()
            .map(|(k, r)| {
                let cost = core.views.slots[k.index()].cost_ms.unwrap_or(f64::NAN);
                format!("{} {r:.1} ({cost:.1} ms)", k.file_stem())
            })
            .collect::<Vec<_>>()
            .join(", ")
    ));
    out.push_str(&format!(
        "slider change (ω ×1.5): first frame showing the new setting (δ(t) view of the new generation) after {}\n",
        b.first_visible_ms.map_or("—".into(), |m| format!("{m:.1} ms"))
    ));
    out.push_str(&format!(
        "slider change: first frame showing the new steady state (spectrum view of a window that starts after the settling time) after {}{}\n",
        b.steady_visible_ms.map_or("— (timed out)".into(), |m| format!("{m:.1} ms")),
        b.steady_sim_s.map_or(String::new(), |t| format!(" ({:.0} ms simulated)", t * 1e3))
    ));
    out.push_str(&stats_line(
        "frame time while a 40-point ω sweep runs",
        &b.sweep_frames_ms,
    ));
    out.push('\n');
    out.push_str(&format!(
        "sweep wall time: {}\n",
        b.sweep_s.map_or("—".into(), |s| format!("{s:.1} s"))
    ));
    if let Some((done, total)) = b.sweep_done {
        out.push_str(&format!(
            "sweep timed out with {done} of {total} points done\n"
        ));
    }
    out
}
