//! Parameter set of the gear pair: the TOML file format of `assets/default-params.toml`.
//!
//! Every key is listed once in [`FIELDS`] with its kind and its valid range, so parsing, the
//! `--set section.key=value` overrides and the error messages all come from one table.

use serde::{Deserialize, Serialize};
use std::fmt;

mod derived;
mod file;
mod literals;
mod mesh_tables;
mod reduced;
mod registry;

use crate::geometry::GearGeometry;
use crate::mesh::{MeshStiffnessSpec, TransmissionErrorSpec};
use literals::{check_float_literals, clip, clip_lines};
pub use literals::{echo_f64, echo_indices, echo_list, parse_f64_exact};
pub use mesh_tables::LIST_KEYS;
use reduced::{is_reduced_key, model_of, reduced_placeholder, reduced_toml};
pub use reduced::{
    DuffingSpec, ReducedModel, SdofEquivalent, SdofForcing, SdofSpec, HELD_GEAR_INERTIA_KG_M2,
};
pub use registry::{
    common_period_s, field_spec, gcd, numeric_quantity, quantity, quantity_of_run,
    revolutions_per_common_period, OperatingPoint, Quantity, Rule, Span, BACKLASH,
    DEFAULT_OMEGA_RAD_S, DUFFING_FORCE, DUFFING_GAMMA, ERROR_AMPLITUDE, FIELDS, GEOMETRY_KEYS,
    GEOMETRY_SWITCH_KEYS, OMEGA, OMEGA_REDUCED, OPTIONAL_KEYS, SDOF_F_ALT, SDOF_ZETA,
};

/// The default parameter set, embedded in the binary (`gearscope params` prints it).
pub const DEFAULT_PARAMS_TOML: &str = include_str!("../../../../assets/default-params.toml");

/// The built-in parameter sets a run can start from (`--preset NAME`), besides the default.
pub const PRESETS: &[(&str, &str)] = &[
    ("default", DEFAULT_PARAMS_TOML),
    (
        "ks1990",
        include_str!("../../../../assets/presets/ks1990.toml"),
    ),
    (
        "sdof-tvms",
        include_str!("../../../../assets/presets/sdof-tvms.toml"),
    ),
    (
        "duffing",
        include_str!("../../../../assets/presets/duffing.toml"),
    ),
];

/// Relative tolerance on the base-circle consistency rb1·z2 = rb2·z1.
pub const BASE_RADIUS_REL_TOL: f64 = 1e-9;
/// Largest parameter file read [bytes].
pub const MAX_FILE_BYTES: u64 = 1_000_000;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gear {
    pub z1: u32,
    pub z2: u32,
    /// Module [m].
    pub module: f64,
    /// Pressure angle [rad].
    pub pressure_angle: f64,
    /// Face width [m].
    pub face_width: f64,
    /// Addendum and dedendum coefficients of the basic rack, h_a* and h_f* [-].
    #[serde(default = "default_addendum")]
    pub addendum_coef: f64,
    #[serde(default = "default_dedendum")]
    pub dedendum_coef: f64,
    /// Profile shift coefficients x1, x2 [-].
    #[serde(default)]
    pub shift1: f64,
    #[serde(default)]
    pub shift2: f64,
    /// Base-circle radii [m].
    pub rb1: f64,
    pub rb2: f64,
    /// Masses [kg].
    pub m1: f64,
    pub m2: f64,
    /// Polar moments of inertia about the mass centres [kg m²].
    #[serde(rename = "J1")]
    pub j1: f64,
    #[serde(rename = "J2")]
    pub j2: f64,
    /// Eccentricities [m].
    pub rho1: f64,
    pub rho2: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    /// Mesh stiffness [N/m].
    pub km: f64,
    /// Mesh damping [N s/m].
    pub cm: f64,
    /// Half backlash [m].
    pub b: f64,
    /// Mean static transmission error [m].
    pub e0: f64,
    /// Static transmission error amplitude [m].
    pub er: f64,
    /// Transmission error phase [rad].
    pub phie: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Support {
    /// Lateral stiffnesses [N/m].
    pub ks1: f64,
    pub ks2: f64,
    /// Torsional stiffnesses [N m/rad].
    pub kt1: f64,
    pub kt2: f64,
    /// Lateral damping [N s/m].
    pub cs1: f64,
    pub cs2: f64,
    /// Torsional damping [N m s/rad].
    pub ct1: f64,
    pub ct2: f64,
}

impl Support {
    /// No shaft springs or dampers (the gears float free, as in the 2-DOF model).
    pub const ZERO: Support = Support {
        ks1: 0.0,
        ks2: 0.0,
        kt1: 0.0,
        kt2: 0.0,
        cs1: 0.0,
        cs2: 0.0,
        ct1: 0.0,
        ct2: 0.0,
    };
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Load {
    /// Mean driving torque [N m].
    #[serde(rename = "Tdm")]
    pub tdm: f64,
    /// Driving torque fluctuation amplitude [N m] at ω1.
    #[serde(rename = "Tdr")]
    pub tdr: f64,
    /// Phase of the driving torque fluctuation [rad].
    pub phid: f64,
    /// Mean load torque [N m].
    #[serde(rename = "Tlm")]
    pub tlm: f64,
    /// Load torque fluctuation amplitude [N m] at ω2.
    #[serde(rename = "Tlr")]
    pub tlr: f64,
    /// Phase of the load torque fluctuation [rad].
    pub phil: f64,
    /// Gravitational acceleration [m/s²] along −y.
    pub g: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// Gravity acts at the mass centre G (adds +m g ρ cos φ to the θ equation).
    pub gravity_at_mass_center: bool,
    /// Mesh damping c_m δ' also inside the backlash gap (paper Eq. 3).
    pub mesh_damping_in_backlash: bool,
}

fn default_addendum() -> f64 {
    GearGeometry::DEFAULT_ADDENDUM
}
fn default_dedendum() -> f64 {
    GearGeometry::DEFAULT_DEDENDUM
}

/// Which values follow from the gear geometry (`docs/MODEL.md`, "Gear geometry"). The geometry
/// is given when a file names one of [`GEOMETRY_SWITCH_KEYS`] or leaves out the base radii.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FromGeometry {
    /// The geometry is given: rb1, rb2 follow from it.
    pub given: bool,
    /// `mesh.km` is the geometry's mean mesh stiffness (ISO 6336-1 c_γα times the face width).
    pub km: bool,
    /// `mesh_stiffness.contact_ratio` is the geometry's transverse contact ratio.
    pub contact_ratio: bool,
}

/// The whole parameter set, SI units throughout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub gear: Gear,
    pub mesh: Mesh,
    pub support: Support,
    pub load: Load,
    pub options: Options,
    /// k_m(t) over the mesh cycle; constant unless the file has a `[mesh_stiffness]` table.
    #[serde(default)]
    pub mesh_stiffness: MeshStiffnessSpec,
    /// Harmonics 2, 3, … of the static transmission error.
    #[serde(default)]
    pub transmission_error: TransmissionErrorSpec,
    #[serde(default)]
    pub from_geometry: FromGeometry,
    /// Set for the reduced models (`[sdof]`, `[duffing]`): the other fields are then their
    /// equivalent gear pair (see [`ReducedModel::equivalent`]).
    #[serde(default)]
    pub reduced: Option<ReducedModel>,
}

/// What went wrong with a parameter set. Every message names the key, the value and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    #[error("cannot read parameter file {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("parameter file is not valid TOML: {0}")]
    Toml(String),
    #[error(
        "unknown section [{section}]; allowed sections: [gear] [mesh] [support] [load] [options] [mesh_stiffness] [transmission_error], or [sdof] / [duffing] for a reduced model"
    )]
    UnknownSection { section: String },
    #[error("unknown key `{key}`; keys allowed in [{section}]: {allowed}")]
    UnknownKey {
        key: String,
        section: String,
        allowed: String,
    },
    #[error("missing key `{key}` ({doc})")]
    Missing { key: String, doc: String },
    #[error("`{key}` = {value}: expected {expected}")]
    WrongType {
        key: String,
        value: String,
        expected: String,
    },
    #[error("`{key}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    #[error("inconsistent parameters: {0}")]
    Inconsistent(String),
    #[error("bad override `{text}`: {reason}")]
    BadOverride { text: String, reason: String },
    #[error(transparent)]
    Mesh(#[from] crate::mesh::MeshError),
    #[error(transparent)]
    Geometry(#[from] crate::geometry::GeometryError),
}

const SECTIONS: &[&str] = &[
    "gear",
    "mesh",
    "support",
    "load",
    "options",
    "mesh_stiffness",
    "transmission_error",
    "sdof",
    "duffing",
];

/// The sections of the 4-DOF gear pair (a reduced model's file has none of them).
const GEAR_SECTIONS: &[&str] = &["gear", "mesh", "support", "load", "options"];

/// A mutable view of one field.
enum Slot<'a> {
    Int(&'a mut u32),
    Float(&'a mut f64),
    Bool(&'a mut bool),
}

/// A value of one field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Int(u32),
    Float(f64),
    Bool(bool),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Int(v) => write!(f, "{v}"),
            // As messages echo numbers: `1e300`, not 301 digits.
            Value::Float(v) => f.write_str(&echo_f64(*v)),
            Value::Bool(v) => write!(f, "{v}"),
        }
    }
}

impl Value {
    pub fn as_f64(&self) -> f64 {
        match *self {
            Value::Int(v) => v as f64,
            Value::Float(v) => v,
            Value::Bool(v) => v as u8 as f64,
        }
    }
}

impl Params {
    /// The embedded default set.
    pub fn default_set() -> Params {
        // The embedded file is checked by a unit test; failing here is a build defect.
        Params::from_toml_str(DEFAULT_PARAMS_TOML).expect("embedded default parameters are valid")
    }

    /// A built-in set by name ([`PRESETS`]).
    pub fn preset(name: &str) -> Result<Params, ParamError> {
        let (_, text) =
            PRESETS
                .iter()
                .find(|(n, _)| *n == name)
                .ok_or_else(|| ParamError::OutOfRange {
                    key: "--preset".into(),
                    value: clip(name),
                    allowed: PRESETS
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", "),
                })?;
        Params::from_toml_str(text)
    }

    /// Reads a parameter file of at most [`MAX_FILE_BYTES`] (whatever it is: a FIFO or a
    /// device is read only that far).
    pub fn from_file(path: &std::path::Path) -> Result<Params, ParamError> {
        use std::io::Read;
        let io = |reason: String| ParamError::Io {
            path: path.display().to_string(),
            reason,
        };
        let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
        if file.metadata().is_ok_and(|m| m.is_dir()) {
            return Err(io("it is a directory".into()));
        }
        let mut bytes = Vec::new();
        file.take(MAX_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| io(e.to_string()))?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(io(format!(
                "it is larger than {} kB; a parameter file is a few lines",
                MAX_FILE_BYTES / 1000
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            io(format!(
                "it is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Params::from_toml_str_in(&text, path.parent())
    }

    /// Parses a complete parameter file: every key of [`FIELDS`] once, nothing else.
    pub fn from_toml_str(text: &str) -> Result<Params, ParamError> {
        Params::from_toml_str_in(text, None)
    }

    fn zeroed() -> Params {
        Params {
            gear: Gear {
                z1: 0,
                z2: 0,
                module: 0.0,
                pressure_angle: 0.0,
                face_width: 0.0,
                addendum_coef: GearGeometry::DEFAULT_ADDENDUM,
                dedendum_coef: GearGeometry::DEFAULT_DEDENDUM,
                shift1: 0.0,
                shift2: 0.0,
                rb1: 0.0,
                rb2: 0.0,
                m1: 0.0,
                m2: 0.0,
                j1: 0.0,
                j2: 0.0,
                rho1: 0.0,
                rho2: 0.0,
            },
            mesh: Mesh {
                km: 0.0,
                cm: 0.0,
                b: 0.0,
                e0: 0.0,
                er: 0.0,
                phie: 0.0,
            },
            support: Support::ZERO,
            load: Load {
                tdm: 0.0,
                tdr: 0.0,
                phid: 0.0,
                tlm: 0.0,
                tlr: 0.0,
                phil: 0.0,
                g: 0.0,
            },
            options: Options {
                gravity_at_mass_center: false,
                mesh_damping_in_backlash: true,
            },
            mesh_stiffness: MeshStiffnessSpec::default(),
            transmission_error: TransmissionErrorSpec::default(),
            from_geometry: FromGeometry::default(),
            reduced: None,
        }
    }

    fn slot(&mut self, path: &str) -> Option<Slot<'_>> {
        use Slot::*;
        Some(match path {
            "gear.z1" => Int(&mut self.gear.z1),
            "gear.z2" => Int(&mut self.gear.z2),
            "gear.module" => Float(&mut self.gear.module),
            "gear.pressure_angle" => Float(&mut self.gear.pressure_angle),
            "gear.face_width" => Float(&mut self.gear.face_width),
            "gear.addendum_coef" => Float(&mut self.gear.addendum_coef),
            "gear.dedendum_coef" => Float(&mut self.gear.dedendum_coef),
            "gear.shift1" => Float(&mut self.gear.shift1),
            "gear.shift2" => Float(&mut self.gear.shift2),
            "gear.rb1" => Float(&mut self.gear.rb1),
            "gear.rb2" => Float(&mut self.gear.rb2),
            "gear.m1" => Float(&mut self.gear.m1),
            "gear.m2" => Float(&mut self.gear.m2),
            "gear.J1" => Float(&mut self.gear.j1),
            "gear.J2" => Float(&mut self.gear.j2),
            "gear.rho1" => Float(&mut self.gear.rho1),
            "gear.rho2" => Float(&mut self.gear.rho2),
            "mesh.km" => Float(&mut self.mesh.km),
            "mesh.cm" => Float(&mut self.mesh.cm),
            "mesh.b" => Float(&mut self.mesh.b),
            "mesh.e0" => Float(&mut self.mesh.e0),
            "mesh.er" => Float(&mut self.mesh.er),
            "mesh.phie" => Float(&mut self.mesh.phie),
            "support.ks1" => Float(&mut self.support.ks1),
            "support.ks2" => Float(&mut self.support.ks2),
            "support.kt1" => Float(&mut self.support.kt1),
            "support.kt2" => Float(&mut self.support.kt2),
            "support.cs1" => Float(&mut self.support.cs1),
            "support.cs2" => Float(&mut self.support.cs2),
            "support.ct1" => Float(&mut self.support.ct1),
            "support.ct2" => Float(&mut self.support.ct2),
            "load.Tdm" => Float(&mut self.load.tdm),
            "load.Tdr" => Float(&mut self.load.tdr),
            "load.phid" => Float(&mut self.load.phid),
            "load.Tlm" => Float(&mut self.load.tlm),
            "load.Tlr" => Float(&mut self.load.tlr),
            "load.phil" => Float(&mut self.load.phil),
            "load.g" => Float(&mut self.load.g),
            "options.gravity_at_mass_center" => Bool(&mut self.options.gravity_at_mass_center),
            "options.mesh_damping_in_backlash" => Bool(&mut self.options.mesh_damping_in_backlash),
            "mesh_stiffness.contact_ratio" => Float(&mut self.mesh_stiffness.contact_ratio),
            "mesh_stiffness.phase" => Float(&mut self.mesh_stiffness.phase),
            _ => return self.reduced_slot(path),
        })
    }

    /// The value of `section.key`, or None for an unknown key.
    pub fn get(&self, path: &str) -> Option<Value> {
        let mut copy = self.clone();
        Some(match copy.slot(path)? {
            Slot::Int(v) => Value::Int(*v),
            Slot::Float(v) => Value::Float(*v),
            Slot::Bool(v) => Value::Bool(*v),
        })
    }

    /// Sets one field, checking its kind and range (not the cross-field consistency: call
    /// [`Params::validate`] once all fields are set).
    pub fn set_value(&mut self, path: &str, value: Value) -> Result<(), ParamError> {
        let spec = field_spec(path).ok_or_else(|| unknown_key(path))?;
        check_rule(spec, value)?;
        self.check_settable(path)?;
        match (self.slot(path).ok_or_else(|| unknown_key(path))?, value) {
            (Slot::Int(s), Value::Int(v)) => *s = v,
            (Slot::Int(s), Value::Float(v)) => *s = v as u32, // admitted by PositiveInt
            (Slot::Float(s), Value::Float(v)) => *s = v,
            (Slot::Float(s), Value::Int(v)) => *s = v as f64,
            (Slot::Bool(s), Value::Bool(v)) => *s = v,
            (_, v) => {
                return Err(ParamError::WrongType {
                    key: path.into(),
                    value: v.to_string(),
                    expected: spec.rule.describe(),
                })
            }
        }
        Ok(())
    }

    /// Sets a numeric field from an f64 (used by sweeps), with the same checks.
    pub fn set_f64(&mut self, path: &str, x: f64) -> Result<(), ParamError> {
        let spec = field_spec(path).ok_or_else(|| unknown_key(path))?;
        let v = match spec.rule {
            Rule::Bool => {
                return Err(ParamError::WrongType {
                    key: path.into(),
                    value: echo_f64(x),
                    expected: "a numeric key (booleans cannot be swept)".into(),
                })
            }
            Rule::PositiveInt => {
                if !Rule::PositiveInt.admits(x) {
                    return Err(out_of_range(spec, &echo_f64(x)));
                }
                Value::Int(x as u32)
            }
            _ => Value::Float(x),
        };
        self.set_value(path, v)?;
        self.give_geometry_if_named(path)?;
        self.derive_from_geometry()?;
        self.validate()
    }

    /// Applies `section.key=value` overrides in order, then validates the whole set.
    pub fn apply_overrides<S: AsRef<str>>(&mut self, overrides: &[S]) -> Result<(), ParamError> {
        for text in overrides {
            let text = text.as_ref();
            let (path, raw) = text
                .split_once('=')
                .ok_or_else(|| ParamError::BadOverride {
                    text: text.into(),
                    reason: "expected section.key=value, e.g. mesh.b=3e-5".into(),
                })?;
            let path = path.trim();
            let raw = raw.trim();
            if mesh_tables::is_list_key(path) {
                mesh_tables::set_from_text(self, path, raw)?;
                continue;
            }
            let spec = field_spec(path).ok_or_else(|| unknown_key(path))?;
            let value = match spec.rule {
                Rule::Bool => match raw {
                    "true" => Value::Bool(true),
                    "false" => Value::Bool(false),
                    _ => return Err(wrong_type(spec, raw)),
                },
                // An integer key takes the integers a file takes: `50`, not `50.0` or `5e1`.
                Rule::PositiveInt => {
                    let x: u64 = raw.parse().map_err(|_| wrong_type(spec, raw))?;
                    if !(1..=100_000).contains(&x) {
                        return Err(out_of_range(spec, raw));
                    }
                    Value::Int(x as u32)
                }
                _ => {
                    let x = parse_f64_exact(raw).map_err(|why| ParamError::WrongType {
                        key: spec.key.into(),
                        value: clip(raw),
                        expected: format!("{} ({why})", spec.rule.describe()),
                    })?;
                    if !spec.rule.admits(x) {
                        return Err(out_of_range(spec, raw));
                    }
                    Value::Float(x)
                }
            };
            self.set_value(path, value)?;
            self.give_geometry_if_named(path)?;
        }
        self.derive_from_geometry()?;
        self.validate()
    }

    /// Checks every field's range and the cross-field consistency.
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in FIELDS {
            if let Some(v) = self.get(spec.key) {
                check_rule(spec, v)?;
            }
        }
        let g = &self.gear;
        let lhs = g.rb1 * g.z2 as f64;
        let rhs = g.rb2 * g.z1 as f64;
        // Compared as rb/z, which cannot overflow (rb1·z2 can, and NaN would pass a `>` test).
        let (a, b) = (g.rb1 / g.z1 as f64, g.rb2 / g.z2 as f64);
        let rel = ((a - b) / b).abs();
        if !(rel <= BASE_RADIUS_REL_TOL) {
            return Err(ParamError::Inconsistent(format!(
                "rb1*z2 = {lhs:e} m but rb2*z1 = {rhs:e} m: the base radii must be in the tooth ratio \
                 (rb1/rb2 = z1/z2 within a relative {BASE_RADIUS_REL_TOL:e}) so that rb1*omega1 = rb2*omega2"
            )));
        }
        if g.rho1 >= g.rb1 {
            return Err(ParamError::OutOfRange {
                key: "gear.rho1".into(),
                value: echo_f64(g.rho1),
                allowed: format!("0 <= rho1 < rb1 = {}", echo_f64(g.rb1)),
            });
        }
        if g.rho2 >= g.rb2 {
            return Err(ParamError::OutOfRange {
                key: "gear.rho2".into(),
                value: echo_f64(g.rho2),
                allowed: format!("0 <= rho2 < rb2 = {}", echo_f64(g.rb2)),
            });
        }
        crate::mesh::StiffnessShape::of(&self.mesh_stiffness)?;
        crate::mesh::ErrorHarmonics::of(&self.transmission_error)?;
        Ok(())
    }

    /// The relative mesh stiffness k_m(ψ)/k̄ in the form the equations evaluate (the set is
    /// valid, so this cannot fail; a set built around `validate` gets the constant one).
    pub fn stiffness_shape(&self) -> crate::mesh::StiffnessShape {
        crate::mesh::StiffnessShape::of(&self.mesh_stiffness)
            .unwrap_or(crate::mesh::StiffnessShape::Constant)
    }

    /// Harmonics 2, 3, … of the transmission error in the form the equations evaluate.
    pub fn error_harmonics(&self) -> crate::mesh::ErrorHarmonics {
        crate::mesh::ErrorHarmonics::of(&self.transmission_error)
            .unwrap_or(crate::mesh::ErrorHarmonics::NONE)
    }
}

fn unknown_key(path: &str) -> ParamError {
    let section = path.split_once('.').map(|(s, _)| s).unwrap_or("");
    if !SECTIONS.contains(&section) {
        return ParamError::UnknownKey {
            key: path.into(),
            section: section.into(),
            allowed: FIELDS.iter().map(|s| s.key).collect::<Vec<_>>().join(", "),
        };
    }
    let allowed: Vec<&str> = FIELDS
        .iter()
        .map(|s| s.key)
        .chain(LIST_KEYS.iter().map(|(k, _)| *k))
        .filter_map(|k| k.strip_prefix(&format!("{section}.")))
        .collect();
    ParamError::UnknownKey {
        key: path.into(),
        section: section.into(),
        allowed: allowed.join(", "),
    }
}

fn wrong_type(spec: &Quantity, raw: &str) -> ParamError {
    ParamError::WrongType {
        key: spec.key.into(),
        value: clip(raw),
        expected: spec.rule.describe(),
    }
}

fn out_of_range(spec: &Quantity, raw: &str) -> ParamError {
    ParamError::OutOfRange {
        key: spec.key.into(),
        value: clip(raw),
        allowed: spec.rule.describe(),
    }
}

fn check_rule(spec: &Quantity, v: Value) -> Result<(), ParamError> {
    let ok = match (spec.rule, v) {
        (Rule::Bool, Value::Bool(_)) => true,
        (Rule::Bool, _) | (_, Value::Bool(_)) => return Err(wrong_type(spec, &v.to_string())),
        (rule, v) => rule.admits(v.as_f64()),
    };
    if ok {
        Ok(())
    } else {
        Err(out_of_range(spec, &v.to_string()))
    }
}

fn toml_value(spec: &Quantity, value: &toml::Value) -> Result<Value, ParamError> {
    let err = || wrong_type(spec, &value.to_string());
    match spec.rule {
        Rule::Bool => value.as_bool().map(Value::Bool).ok_or_else(err),
        Rule::PositiveInt => match value {
            toml::Value::Integer(i) => {
                if *i >= 1 && *i <= 100_000 {
                    Ok(Value::Int(*i as u32))
                } else {
                    Err(out_of_range(spec, &i.to_string()))
                }
            }
            _ => Err(err()),
        },
        _ => match value {
            toml::Value::Float(x) => Ok(Value::Float(*x)),
            toml::Value::Integer(i) => Ok(Value::Float(*i as f64)),
            _ => Err(err()),
        },
    }
}
