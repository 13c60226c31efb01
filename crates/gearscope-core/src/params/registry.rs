//! The registry: every quantity a user can set, sweep, map or drag, once, with its key,
//! symbol, unit, valid range and a one-line doc. The parameter file, `--set`, the command
//! line, the window's sliders, sweeps, maps and figure labels all read it; a range is checked
//! here and nowhere else.
//!
//! The file's keys are [`FIELDS`], in file order. The driving-gear speed ω is a quantity too
//! ([`OMEGA`]) but not a key of the file: it is set per run (`--omega`, a slider, a sweep).

/// The kind and the valid range of one key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Integer ≥ 1 (and ≤ 100 000).
    PositiveInt,
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// Any finite number.
    Finite,
    /// Finite, in the open interval (lo, hi).
    OpenInterval(f64, f64),
    /// Finite, in the half-open interval (lo, hi].
    LeftOpenInterval(f64, f64),
    /// Finite, in the closed interval [lo, hi].
    ClosedInterval(f64, f64),
    /// true or false.
    Bool,
}

impl Rule {
    pub fn describe(&self) -> String {
        match self {
            Rule::PositiveInt => "an integer from 1 to 100000".into(),
            Rule::Positive => "a finite number > 0".into(),
            Rule::NonNegative => "a finite number >= 0".into(),
            Rule::Finite => "a finite number".into(),
            Rule::OpenInterval(lo, hi) => {
                format!("a finite number in the open interval ({lo}, {hi})")
            }
            Rule::LeftOpenInterval(lo, hi) => format!("a finite number in ({lo}, {hi}]"),
            Rule::ClosedInterval(lo, hi) => format!("a finite number in [{lo}, {hi}]"),
            Rule::Bool => "true or false".into(),
        }
    }

    pub(crate) fn admits(&self, x: f64) -> bool {
        match *self {
            Rule::PositiveInt => (1.0..=100_000.0).contains(&x) && x.fract() == 0.0,
            Rule::Positive => x.is_finite() && x > 0.0,
            Rule::NonNegative => x.is_finite() && x >= 0.0,
            Rule::Finite => x.is_finite(),
            Rule::OpenInterval(lo, hi) => x.is_finite() && x > lo && x < hi,
            Rule::LeftOpenInterval(lo, hi) => x.is_finite() && x > lo && x <= hi,
            Rule::ClosedInterval(lo, hi) => x.is_finite() && x >= lo && x <= hi,
            Rule::Bool => true,
        }
    }
}

/// One quantity: `key` (`section.key` in the file, or `omega`), the symbol a figure writes
/// (`b`, `eᵣ`, `ω`: Greek and Unicode subscripts, as printed; `r_b1`, `T_dm` and `φ_d` keep
/// the underscore, Unicode having no subscript b or d), the SI unit (empty for counts and
/// switches), its rule (kind and valid range), a short name, and the range a slider or a
/// default sweep spans, where it has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    pub key: &'static str,
    pub symbol: &'static str,
    /// A few words, lower case: "half backlash".
    pub name: &'static str,
    pub unit: &'static str,
    pub rule: Rule,
    pub span: Option<Span>,
}

/// The range a slider spans (a working range, inside the valid one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub min: f64,
    pub max: f64,
    /// The slider position is linear in log10 of the value.
    pub log: bool,
}

impl Span {
    pub const fn linear(min: f64, max: f64) -> Span {
        Span {
            min,
            max,
            log: false,
        }
    }
    pub const fn log(min: f64, max: f64) -> Span {
        Span {
            min,
            max,
            log: true,
        }
    }
}

impl Quantity {
    /// The one-line doc: "half backlash [m]".
    pub fn doc(&self) -> String {
        if self.unit.is_empty() {
            self.name.to_string()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }

    /// An axis label: "half backlash b [m]".
    pub fn axis_label(&self) -> String {
        let mut s = self.name.to_string();
        if !self.symbol.is_empty() {
            s = format!("{s} {}", self.symbol);
        }
        if !self.unit.is_empty() {
            s = format!("{s} [{}]", self.unit);
        }
        s
    }

    /// A short label: "b [m]" (the symbol, or the key where there is none).
    pub fn short_label(&self) -> String {
        let sym = if self.symbol.is_empty() {
            self.key
        } else {
            self.symbol
        };
        if self.unit.is_empty() {
            sym.to_string()
        } else {
            format!("{sym} [{}]", self.unit)
        }
    }

    /// What the rule admits, in words, with the unit: "a finite number > 0 rad/s".
    pub fn allowed(&self) -> String {
        let r = self.rule.describe();
        if self.unit.is_empty() || matches!(self.rule, Rule::Bool | Rule::PositiveInt) {
            r
        } else {
            format!("{r} {}", self.unit)
        }
    }

    /// Whether `x` is a valid value of this quantity (the range check, done here only).
    pub fn admits(&self, x: f64) -> bool {
        self.rule.admits(x)
    }

    /// `x` as a valid value, or the error that names the key, the value and the range.
    pub fn check(&self, x: f64) -> Result<f64, super::ParamError> {
        if self.admits(x) {
            Ok(x)
        } else {
            Err(super::ParamError::OutOfRange {
                key: self.key.into(),
                value: super::echo_f64(x),
                allowed: self.allowed(),
            })
        }
    }
}

const fn q(
    key: &'static str,
    symbol: &'static str,
    name: &'static str,
    unit: &'static str,
    rule: Rule,
) -> Quantity {
    Quantity {
        key,
        symbol,
        name,
        unit,
        rule,
        span: None,
    }
}

/// The driving-gear speed ω1 [rad/s]: set per run, not a key of the parameter file.
pub const OMEGA: Quantity = Quantity {
    span: Some(Span::linear(200.0, 6000.0)),
    ..q("omega", "ω", "rotational speed", "rad/s", Rule::Positive)
};

/// The reduced models' forcing frequency Ω = ω_m/ω_n (non-dimensional): the same key `omega`,
/// with its own symbol and slider range.
pub const OMEGA_REDUCED: Quantity = Quantity {
    span: Some(Span::linear(0.2, 3.0)),
    ..q(
        "omega",
        "Ω",
        "forcing frequency over ω_n",
        "",
        Rule::Positive,
    )
};

/// The sliders' quantities of the reduced models (besides Ω): their forcing and damping.
pub const SDOF_F_ALT: Quantity = Quantity {
    span: Some(Span::linear(0.0, 0.5)),
    ..q(
        "sdof.f_alt",
        "Fₐ",
        "alternating force over k b",
        "",
        Rule::NonNegative,
    )
};
pub const SDOF_ZETA: Quantity = Quantity {
    span: Some(Span::log(0.005, 0.3)),
    ..q("sdof.zeta", "ζ", "damping ratio", "", Rule::NonNegative)
};
pub const DUFFING_FORCE: Quantity = Quantity {
    span: Some(Span::linear(0.0, 1.0)),
    ..q(
        "duffing.force",
        "F",
        "forcing amplitude",
        "",
        Rule::NonNegative,
    )
};
pub const DUFFING_GAMMA: Quantity = Quantity {
    span: Some(Span::linear(-0.05, 0.5)),
    ..q("duffing.gamma", "γ", "cubic stiffness", "", Rule::Finite)
};

/// The speed [rad/s] a single case, a figure, `modes` and the window start at when none is
/// given (the paper's validation case, Fig. 2).
pub const DEFAULT_OMEGA_RAD_S: f64 = 2000.0;

/// The half backlash b [m] (`mesh.b`), one of the three quantities with a slider.
pub const BACKLASH: Quantity = Quantity {
    span: Some(Span::log(1e-6, 2e-4)),
    ..q("mesh.b", "b", "half backlash", "m", Rule::NonNegative)
};

/// The transmission-error amplitude eᵣ [m] (`mesh.er`), one of the three with a slider.
pub const ERROR_AMPLITUDE: Quantity = Quantity {
    span: Some(Span::linear(0.0, 6e-5)),
    ..q(
        "mesh.er",
        "eᵣ",
        "transmission error amplitude",
        "m",
        Rule::NonNegative,
    )
};

/// Every key of the parameter file, in file order.
#[rustfmt::skip]
pub const FIELDS: &[Quantity] = &[
    q("gear.z1", "z₁", "teeth of the driving gear", "", Rule::PositiveInt),
    q("gear.z2", "z₂", "teeth of the driven gear", "", Rule::PositiveInt),
    q("gear.module", "mₙ", "module", "m", Rule::Positive),
    q("gear.pressure_angle", "α", "pressure angle", "rad", Rule::OpenInterval(0.0, std::f64::consts::FRAC_PI_2)),
    q("gear.face_width", "w", "face width", "m", Rule::Positive),
    q("gear.addendum_coef", "hₐ*", "addendum coefficient of the basic rack", "", Rule::LeftOpenInterval(0.0, 2.0)),
    q("gear.dedendum_coef", "h_f*", "dedendum coefficient of the basic rack", "", Rule::LeftOpenInterval(0.0, 2.5)),
    q("gear.shift1", "x₁", "profile shift coefficient, driving gear", "", Rule::ClosedInterval(-1.0, 1.0)),
    q("gear.shift2", "x₂", "profile shift coefficient, driven gear", "", Rule::ClosedInterval(-1.0, 1.0)),
    q("gear.rb1", "r_b1", "base-circle radius of the driving gear", "m", Rule::Positive),
    q("gear.rb2", "r_b2", "base-circle radius of the driven gear", "m", Rule::Positive),
    q("gear.m1", "m₁", "mass of the driving gear", "kg", Rule::Positive),
    q("gear.m2", "m₂", "mass of the driven gear", "kg", Rule::Positive),
    q("gear.J1", "J₁", "moment of inertia of the driving gear", "kg m^2", Rule::Positive),
    q("gear.J2", "J₂", "moment of inertia of the driven gear", "kg m^2", Rule::Positive),
    q("gear.rho1", "ρ₁", "eccentricity of the driving gear", "m", Rule::NonNegative),
    q("gear.rho2", "ρ₂", "eccentricity of the driven gear", "m", Rule::NonNegative),
    q("mesh.km", "kₘ", "mesh stiffness", "N/m", Rule::Positive),
    q("mesh.cm", "cₘ", "mesh damping", "N s/m", Rule::NonNegative),
    BACKLASH,
    q("mesh.e0", "e₀", "mean static transmission error", "m", Rule::Finite),
    ERROR_AMPLITUDE,
    q("mesh.phie", "φₑ", "transmission error phase", "rad", Rule::Finite),
    q("support.ks1", "kₛ₁", "lateral stiffness, driving gear", "N/m", Rule::Positive),
    q("support.ks2", "kₛ₂", "lateral stiffness, driven gear", "N/m", Rule::Positive),
    q("support.kt1", "kₜ₁", "torsional stiffness, driving gear", "N m/rad", Rule::NonNegative),
    q("support.kt2", "kₜ₂", "torsional stiffness, driven gear", "N m/rad", Rule::NonNegative),
    q("support.cs1", "cₛ₁", "lateral damping, driving gear", "N s/m", Rule::NonNegative),
    q("support.cs2", "cₛ₂", "lateral damping, driven gear", "N s/m", Rule::NonNegative),
    q("support.ct1", "cₜ₁", "torsional damping, driving gear", "N m s/rad", Rule::NonNegative),
    q("support.ct2", "cₜ₂", "torsional damping, driven gear", "N m s/rad", Rule::NonNegative),
    q("load.Tdm", "T_dm", "mean driving torque", "N m", Rule::Finite),
    q("load.Tdr", "T_dr", "driving torque fluctuation", "N m", Rule::NonNegative),
    q("load.phid", "φ_d", "driving torque phase", "rad", Rule::Finite),
    q("load.Tlm", "Tₗₘ", "mean load torque", "N m", Rule::Finite),
    q("load.Tlr", "Tₗᵣ", "load torque fluctuation", "N m", Rule::NonNegative),
    q("load.phil", "φₗ", "load torque phase", "rad", Rule::Finite),
    q("load.g", "g", "gravitational acceleration", "m/s^2", Rule::NonNegative),
    q("options.gravity_at_mass_center", "", "gravity acts at the mass centre", "", Rule::Bool),
    q("options.mesh_damping_in_backlash", "", "mesh damping also inside the gap", "", Rule::Bool),
    q("mesh_stiffness.contact_ratio", "ε", "contact ratio", "", Rule::LeftOpenInterval(1.0, 2.5)),
    q("mesh_stiffness.phase", "ψₖ", "centre of the double-pair zone", "cycles", Rule::Finite),
    SDOF_ZETA,
    q("sdof.f_mean", "Fₘ", "mean force over k b", "", Rule::Finite),
    SDOF_F_ALT,
    q("duffing.zeta", "ζ", "damping ratio", "", Rule::NonNegative),
    q("duffing.alpha", "α", "linear stiffness", "", Rule::Positive),
    DUFFING_GAMMA,
    DUFFING_FORCE,
];

/// Keys a file may leave out, with the value they then take. The geometry keys default to the
/// standard basic rack without profile shift; `mesh_stiffness.contact_ratio` to the
/// geometry's (or 1.6 where the geometry is not given, used only by `kind = "rectangular"`).
pub const OPTIONAL_KEYS: &[(&str, f64)] = &[
    ("gear.addendum_coef", 1.0),
    ("gear.dedendum_coef", 1.25),
    ("gear.shift1", 0.0),
    ("gear.shift2", 0.0),
    ("mesh_stiffness.contact_ratio", 1.6),
    ("mesh_stiffness.phase", 0.0),
];

/// Keys that follow from the geometry when it is given (see `docs/MODEL.md`, "Gear geometry"):
/// a file that gives the geometry may leave them out, and one that gives them must agree.
pub const GEOMETRY_KEYS: &[&str] = &["gear.rb1", "gear.rb2", "mesh.km"];

/// The keys whose presence in a file means "the geometry is given".
pub const GEOMETRY_SWITCH_KEYS: &[&str] = &[
    "gear.addendum_coef",
    "gear.dedendum_coef",
    "gear.shift1",
    "gear.shift2",
];

/// The quantity of a file key (`mesh.b`), or None.
pub fn field_spec(key: &str) -> Option<&'static Quantity> {
    FIELDS.iter().find(|s| s.key == key)
}

/// Any quantity: a file key, or `omega`.
pub fn quantity(key: &str) -> Option<&'static Quantity> {
    if key == OMEGA.key {
        Some(&OMEGA)
    } else {
        field_spec(key)
    }
}

/// The common period Tc [s] of the forcing at speed `omega_rad_s`: z2 / gcd(z1, z2)
/// revolutions of the driving gear, after which mesh and both shafts are in phase again.
pub fn common_period_s(z1: u32, z2: u32, omega_rad_s: f64) -> f64 {
    2.0 * std::f64::consts::PI / omega_rad_s * revolutions_per_common_period(z1, z2) as f64
}

/// Driving-gear revolutions in one common period: z2 / gcd(z1, z2).
pub fn revolutions_per_common_period(z1: u32, z2: u32) -> u32 {
    z2 / gcd(z1, z2)
}

/// Greatest common divisor.
pub fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Rule {
    /// A key of this rule holds a number (it can be swept or mapped).
    pub fn is_numeric(&self) -> bool {
        !matches!(self, Rule::Bool)
    }
}

/// A parameter set and the speed it runs at: everything a [`Quantity`] can be set on, so that
/// a sweep or a map over `omega` takes the same path as one over `mesh.b`.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    pub params: super::Params,
    /// Driving-gear speed ω1 [rad/s].
    pub omega: f64,
}

impl OperatingPoint {
    /// Sets the numeric quantity `key` to `x`, checked against its range (and, for a file key,
    /// the whole set's consistency).
    pub fn set(&mut self, key: &str, x: f64) -> Result<(), super::ParamError> {
        if key == OMEGA.key {
            self.omega = OMEGA.check(x)?;
            Ok(())
        } else {
            self.params.set_f64(key, x)
        }
    }

    /// The value of the quantity `key`, or None for an unknown key.
    pub fn get(&self, key: &str) -> Option<f64> {
        if key == OMEGA.key {
            Some(self.omega)
        } else {
            self.params.get(key).map(|v| v.as_f64())
        }
    }
}

/// The quantity `key` names for a run of the reduced models (`reduced`): `omega` is then Ω,
/// non-dimensional; every other key is itself.
pub fn quantity_of_run(key: &str, reduced: bool) -> Option<&'static Quantity> {
    if reduced && key == OMEGA.key {
        Some(&OMEGA_REDUCED)
    } else {
        quantity(key)
    }
}

/// A quantity that can be swept or mapped: a numeric file key or `omega`; the error names the
/// key and what is allowed.
pub fn numeric_quantity(key: &str) -> Option<&'static Quantity> {
    quantity(key).filter(|q| q.rule.is_numeric())
}
