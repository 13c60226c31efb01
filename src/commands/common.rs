//! What several commands share: the run rules of the command line (`sweep`, `map`, `slurm`),
//! the Lyapunov settings (those and `simulate`), and a quiet XDG runtime directory for the GPU
//! (the commands that may draw: `figure`, `gui`, `map`, `merge`, `bench --figures`).

use crate::cli;
use anyhow::{bail, Result};
use gearscope_core::lyapunov::LyapunovSettings;
use gearscope_core::params::Params;
use gearscope_core::sim::CaseLimits;
use gearscope_core::solver::{IntegratorSettings, Method};
use gearscope_core::sweep::SweepSpec;

/// `template` with the run rules of the command line: run length, integrator, model, λ.
pub(crate) fn run_rules(
    a: &cli::RunRuleArgs,
    p: &Params,
    template: SweepSpec,
) -> Result<SweepSpec> {
    let omega = a.omega.unwrap_or(a.model.default_omega());
    // The step fits the fastest forcing of the run (the swept range's top where ω is swept).
    let fastest = if template.param == "omega" {
        template.to.max(omega)
    } else {
        omega
    };
    let spec = SweepSpec {
        omega,
        model: a.model,
        integrator: IntegratorSettings {
            method: a.method,
            dt: a.dt.unwrap_or(a.model.default_dt(fastest)),
            rtol: a.rtol,
        },
        // Without --dt the oscillators take their own step at each point's Ω.
        dt_per_point: a.dt.is_none() && a.model.is_reduced(),
        t_min: a.t_min.unwrap_or(a.model.default_t_min()),
        periods: a.periods.unwrap_or(a.model.default_periods()),
        transient_fraction: a.transient,
        limits: a.limits.limits()?,
        ..template
    };
    Ok(SweepSpec {
        // λ1 and λ2: what the classifier needs.
        // On unless turned off, for the model and method the exponents are defined for; asked
        // for explicitly elsewhere, it is refused with the reason.
        lyapunov: lyapunov_settings(
            !a.no_lyapunov
                && (a.lyapunov
                    || (spec.integrator.method == Method::Newmark
                        && p.options.mesh_damping_in_backlash)),
            a.lyapunov_method,
            a.lyapunov_time,
            &spec.integrator,
            p,
            &spec.limits,
        )?
        .map(|l| LyapunovSettings {
            exponents: 2,
            settle_limit: a.settle_limit,
            ..l
        }),
        ..spec
    })
}

/// The exponents' settings of `--lyapunov …`, checked before any work (None without it).
pub(crate) fn lyapunov_settings(
    on: bool,
    method: gearscope_core::lyapunov::LyapunovMethod,
    time: Option<f64>,
    integrator: &IntegratorSettings,
    p: &Params,
    limits: &CaseLimits,
) -> Result<Option<LyapunovSettings>> {
    if !on {
        return Ok(None);
    }
    if integrator.method != Method::Newmark {
        bail!(
            "--lyapunov measures the exponents of the Newmark trajectory: use --method newmark (not {})",
            integrator.method
        );
    }
    if !p.options.mesh_damping_in_backlash {
        bail!("--lyapunov needs options.mesh_damping_in_backlash = true: without mesh damping in the gap the vector field jumps at δ = ±b, and the exponents would need saltation matrices, which gearscope does not apply");
    }
    if let Some(t) = time {
        // Fewer steps resolve nothing: the halves that give the uncertainty would hold no
        // re-orthonormalisation.
        let min_steps = LyapunovSettings::default().min_measured_steps() as f64;
        let steps = t / integrator.dt;
        if !(t.is_finite() && steps >= min_steps && steps <= limits.max_steps) {
            bail!(
                "--lyapunov-time = {} is out of range: allowed at least {min_steps} steps ({:e} s at --dt {:e} s; a shorter measurement resolves no exponent) and at most --max-steps steps",
                gearscope_core::params::echo_f64(t),
                min_steps * integrator.dt,
                integrator.dt
            );
        }
    }
    Ok(Some(LyapunovSettings {
        method,
        measure_s: time,
        ..LyapunovSettings::default()
    }))
}

/// The private XDG runtime directory of [`quiet_xdg_runtime_dir`]: removed when dropped (at
/// the command's end), or by the interrupt handler.
#[must_use = "the directory is removed when this is dropped"]
pub(crate) struct RuntimeDir(Option<std::path::PathBuf>);

impl Drop for RuntimeDir {
    fn drop(&mut self) {
        if let Some(dir) = self.0.take() {
            let _ = std::fs::remove_dir_all(&dir);
            gearscope_core::files::forget_temporary(&dir);
        }
    }
}

/// Mesa's window-system code complains when XDG_RUNTIME_DIR is unset (as in CI); give it a
/// private directory so the complaint does not hide real messages. Call it before any thread
/// that may read the environment, and keep the guard for the command's length.
pub(crate) fn quiet_xdg_runtime_dir() -> RuntimeDir {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return RuntimeDir(None);
    }
    let dir = std::env::temp_dir().join(format!("gearscope-xdg-{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_err() {
        return RuntimeDir(None);
    }
    gearscope_core::files::register_temporary(&dir);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    }
    std::env::set_var("XDG_RUNTIME_DIR", &dir);
    RuntimeDir(Some(dir))
}
