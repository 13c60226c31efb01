//! What a finished case reports: the signals its spectra are made of, and its summary (the
//! JSON of `gearscope simulate --summary`).

use super::*;

/// Signals that spectra and figures can be made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Signal {
    Y1,
    Theta1,
    Y2,
    Theta2,
    Delta,
    Fm,
}

impl Signal {
    pub const ALL: [Signal; 6] = [
        Signal::Y1,
        Signal::Theta1,
        Signal::Y2,
        Signal::Theta2,
        Signal::Delta,
        Signal::Fm,
    ];
    pub fn name(&self) -> &'static str {
        match self {
            Signal::Y1 => "y1",
            Signal::Theta1 => "theta1",
            Signal::Y2 => "y2",
            Signal::Theta2 => "theta2",
            Signal::Delta => "delta",
            Signal::Fm => "Fm",
        }
    }
    pub fn unit(&self) -> &'static str {
        match self {
            Signal::Y1 | Signal::Y2 | Signal::Delta => "m",
            Signal::Theta1 | Signal::Theta2 => "rad",
            Signal::Fm => "N",
        }
    }
    pub fn of(&self, s: &Sample) -> f64 {
        match self {
            Signal::Y1 => s.q[0],
            Signal::Theta1 => s.q[1],
            Signal::Y2 => s.q[2],
            Signal::Theta2 => s.q[3],
            Signal::Delta => s.delta,
            Signal::Fm => s.mesh_force,
        }
    }
    pub fn rate_of(&self, s: &Sample) -> f64 {
        match self {
            Signal::Y1 => s.v[0],
            Signal::Theta1 => s.v[1],
            Signal::Y2 => s.v[2],
            Signal::Theta2 => s.v[3],
            Signal::Delta => s.delta_dot,
            Signal::Fm => f64::NAN,
        }
    }
}

impl CaseResult {
    pub fn f_r(&self) -> f64 {
        self.spec.omega / (2.0 * std::f64::consts::PI)
    }
    pub fn f_m(&self) -> f64 {
        self.z1 as f64 * self.f_r()
    }
    /// Analysis sample interval [s].
    pub fn sample_interval(&self) -> f64 {
        self.grid.dt * self.grid.stride as f64
    }
    /// The samples of the whole-period window (one period-closing sample dropped).
    fn window_samples(&self) -> &[Sample] {
        let n = self.steady.len();
        if n > 1 {
            &self.steady[..n - 1]
        } else {
            &self.steady
        }
    }
    pub fn series(&self, sig: Signal) -> Vec<f64> {
        self.window_samples().iter().map(|s| sig.of(s)).collect()
    }
    pub fn spectrum(&self, sig: Signal) -> Spectrum {
        Spectrum::of(&self.series(sig), self.sample_interval())
    }
    /// The steady window's analysis (statistics, impact classes, δ spectrum, motion type).
    pub fn steady(&self) -> SteadyAnalysis {
        SteadyAnalysis::of(
            self.window_samples(),
            &self.poincare(),
            self.window_samples(),
            self.b,
            self.sample_interval(),
        )
    }
    /// How far the section is from closing at the end of the window
    /// ([`crate::analysis::section_mismatch`]).
    pub fn section_mismatch(&self) -> Option<(f64, f64)> {
        crate::analysis::section_mismatch(&self.poincare(), self.window_samples())
    }
    /// Poincaré points: the steady samples at whole driving-gear revolutions.
    pub fn poincare(&self) -> Vec<Sample> {
        let per_rev = self.grid.samples_per_rev as usize;
        self.steady
            .iter()
            .step_by(per_rev.max(1))
            .copied()
            .collect()
    }

    pub fn summary(&self, peaks_per_signal: usize) -> Summary {
        let a = self.steady();
        let st = a.stats;
        let (f_r, f_m) = (self.f_r(), self.f_m());
        let peaks = [
            Signal::Delta,
            Signal::Y1,
            Signal::Theta1,
            Signal::Y2,
            Signal::Theta2,
        ]
        .iter()
        .map(|s| SignalPeaks {
            signal: s.name().into(),
            unit: s.unit().into(),
            peaks: if *s == Signal::Delta {
                a.delta_spectrum.peaks(peaks_per_signal, f_r, f_m)
            } else {
                self.spectrum(*s).peaks(peaks_per_signal, f_r, f_m)
            },
        })
        .collect();
        Summary {
            model: self.spec.model,
            method: self.spec.integrator.method,
            omega: self.spec.omega,
            omega2: self.omega2,
            f_r,
            f_m,
            common_period: self.grid.common_period(),
            dt: self.grid.dt,
            t_end: self.window.total_steps as f64 * self.grid.dt,
            window_start: self.window.start_step as f64 * self.grid.dt,
            window_common_periods: self.window.common_periods,
            diverged: self.diverged.as_ref().map(|d| d.to_string()),
            diverged_at_s: self.diverged.as_ref().map(|d| d.t()),
            delta: st,
            delta_a1: a.delta_spectrum.amplitude_at(f_m),
            oscillator: self.spec.model.is_reduced().then(|| OscillatorStats {
                // x = δ/b with b = 1 (sdof) or δ itself (duffing, b = 0).
                x_min: st.delta_min,
                x_max: st.delta_max,
                x_mean: st.delta_mean,
                x_a1: a.delta_spectrum.amplitude_at(f_m),
            }),
            b: self.b,
            impact: a.impact,
            impact_paper: a.impact_paper,
            impact_definition: crate::analysis::IMPACT_DEFINITION_NOTE.into(),
            motion: a.motion.class(self.grid.revs_per_common_period).name(),
            motion_basis: MOTION_BASIS_SECTION.into(),
            section_motion: a.motion.describe_with(self.grid.revs_per_common_period),
            poincare_clusters: a.poincare_clusters,
            stats: self.stats,
            peaks,
        }
    }
}

/// What a verdict rests on ([`Summary::motion_basis`]).
pub const MOTION_BASIS_SECTION: &str =
    "Poincaré section alone (periodic when it closes; it cannot tell quasi-periodic from chaotic)";
pub const MOTION_BASIS_LYAPUNOV: &str = "Lyapunov exponents λ1, λ2 with the Poincaré section";

impl Summary {
    /// Takes the verdict of the measured exponents as the run's one motion verdict.
    pub fn set_measured_motion(&mut self, verdict: &str) {
        self.motion = verdict.into();
        self.motion_basis = MOTION_BASIS_LYAPUNOV.into();
    }

    /// Keys that hold results of the steady window: null for a run that diverged.
    pub const RESULT_KEYS: [&'static str; 19] = [
        "delta_a1",
        "x_min",
        "x_max",
        "x_mean",
        "x_a1",
        "section_motion",
        "motion_basis",
        "delta_max",
        "delta_min",
        "delta_mean",
        "delta_rms",
        "separated_fraction",
        "back_contact_fraction",
        "impact",
        "impact_paper",
        "motion",
        "poincare_clusters",
        "peaks",
        "window_common_periods",
    ];

    /// The summary JSON. A run that diverged says so (`diverged` with `t_s` and `reason`) and
    /// its results are null: no statistic of a blown-up state is written as if it were one.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or_default();
        if let (Some(reason), Some(obj)) = (&self.diverged, v.as_object_mut()) {
            for k in Self::RESULT_KEYS {
                if obj.contains_key(k) {
                    obj.insert(k.into(), serde_json::Value::Null);
                }
            }
            obj.insert(
                "diverged".into(),
                serde_json::json!({ "t_s": self.diverged_at_s, "reason": reason }),
            );
            obj.remove("diverged_at_s");
        }
        v
    }
}

/// x over the steady window of a reduced model (x = δ/b, b = 1; the Duffing's x = δ).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct OscillatorStats {
    pub x_min: f64,
    pub x_max: f64,
    pub x_mean: f64,
    /// Amplitude of x at the forcing frequency Ω (its first harmonic).
    pub x_a1: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct SignalPeaks {
    pub signal: String,
    pub unit: String,
    pub peaks: Vec<Peak>,
}

/// The summary JSON of `gearscope simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub model: ModelKind,
    pub method: Method,
    pub omega: f64,
    pub omega2: f64,
    pub f_r: f64,
    pub f_m: f64,
    pub common_period: f64,
    pub dt: f64,
    pub t_end: f64,
    pub window_start: f64,
    pub window_common_periods: u64,
    pub diverged: Option<String>,
    /// When the run diverged [s] (time since its start).
    pub diverged_at_s: Option<f64>,
    /// δ over the steady window (its keys stand at the top level of the JSON).
    #[serde(flatten)]
    pub delta: crate::analysis::DeltaStats,
    /// Amplitude of δ at the mesh frequency f_m, its first harmonic [m] (NaN if f_m is not a
    /// bin of the window's spectrum).
    pub delta_a1: f64,
    /// The oscillators' coordinate x (sdof, duffing), at the top level of the JSON.
    #[serde(flatten)]
    pub oscillator: Option<OscillatorStats>,
    pub b: f64,
    pub impact: Impact,
    pub impact_paper: Impact,
    pub impact_definition: String,
    /// The run's one motion verdict (`period-N`, `quasi-periodic`, `chaotic` or
    /// `undetermined`): the exponents' when they were measured
    /// ([`Summary::set_measured_motion`]), else the section's alone; `motion_basis` says which.
    pub motion: String,
    pub motion_basis: String,
    /// What the Poincaré section shows, in words (its period in revolutions or Tc).
    pub section_motion: String,
    /// Distinct clusters among the once-per-revolution Poincaré points.
    pub poincare_clusters: usize,
    pub stats: RunStats,
    pub peaks: Vec<SignalPeaks>,
}
