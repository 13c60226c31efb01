//! The parameter file's `[mesh_stiffness]` and `[transmission_error]` tables: the keys that are
//! not numbers of the registry (a kind, coefficient lists, a table file), read and written here.
//! Their numeric keys (`mesh_stiffness.contact_ratio`, `mesh_stiffness.phase`) are registry
//! keys like any other, so they can be set, swept and mapped.

use super::{clip, ParamError, Params};
use crate::mesh::{PeriodicTable, StiffnessKind, MAX_HARMONICS, MAX_TABLE_POINTS};
use std::path::Path;

/// The list and text keys of the two tables, with their one-line docs.
pub const LIST_KEYS: &[(&str, &str)] = &[
    (
        "mesh_stiffness.kind",
        "\"constant\", \"fourier\", \"rectangular\" or \"table\"",
    ),
    (
        "mesh_stiffness.cos",
        "cosine amplitudes relative to the mean, harmonics 1, 2, ...",
    ),
    (
        "mesh_stiffness.sin",
        "sine amplitudes relative to the mean, harmonics 1, 2, ...",
    ),
    (
        "mesh_stiffness.file",
        "CSV of k [N/m] over one mesh period: columns phase (cycles), k",
    ),
    (
        "mesh_stiffness.source",
        "where the table was read from (informational)",
    ),
    (
        "mesh_stiffness.table_phase",
        "table: mesh phase of each point [cycles, 0 <= x < 1]",
    ),
    (
        "mesh_stiffness.table_k",
        "table: mesh stiffness at each point [N/m]",
    ),
    (
        "transmission_error.amplitude",
        "amplitudes of harmonics 2, 3, ... [m]",
    ),
    (
        "transmission_error.phase",
        "phases of harmonics 2, 3, ... [rad]",
    ),
    (
        "sdof.forcing",
        "\"te\" (F_a Omega^2 cos Omega t, from the transmission error) or \"force\"",
    ),
];

/// Whether `section.key` is one of [`LIST_KEYS`].
pub fn is_list_key(path: &str) -> bool {
    LIST_KEYS.iter().any(|(k, _)| *k == path)
}

fn kind_of(path: &str, text: &str) -> Result<StiffnessKind, ParamError> {
    match text {
        "constant" => Ok(StiffnessKind::Constant),
        "fourier" => Ok(StiffnessKind::Fourier),
        "rectangular" => Ok(StiffnessKind::Rectangular),
        "table" => Ok(StiffnessKind::Table),
        _ => Err(ParamError::WrongType {
            key: path.into(),
            value: clip(text),
            expected: "one of \"constant\", \"fourier\", \"rectangular\", \"table\"".into(),
        }),
    }
}

fn numbers(path: &str, value: &toml::Value, most: usize) -> Result<Vec<f64>, ParamError> {
    let wrong = || ParamError::WrongType {
        key: path.into(),
        value: clip(&value.to_string()),
        expected: format!("a list of at most {most} finite numbers, e.g. [0.1, -0.02]"),
    };
    let list = value.as_array().ok_or_else(wrong)?;
    if list.len() > most {
        return Err(wrong());
    }
    list.iter()
        .map(|v| match v {
            toml::Value::Float(x) if x.is_finite() => Ok(*x),
            toml::Value::Integer(i) => Ok(*i as f64),
            _ => Err(wrong()),
        })
        .collect()
}

/// Sets one list or text key from the file; a table file is read relative to `base_dir`.
pub fn set_from_toml(
    p: &mut Params,
    path: &str,
    value: &toml::Value,
    base_dir: Option<&Path>,
) -> Result<(), ParamError> {
    let spec = &mut p.mesh_stiffness;
    match path {
        "mesh_stiffness.kind" => {
            let text = value.as_str().ok_or_else(|| ParamError::WrongType {
                key: path.into(),
                value: clip(&value.to_string()),
                expected: "a string: \"constant\", \"fourier\", \"rectangular\" or \"table\""
                    .into(),
            })?;
            spec.kind = kind_of(path, text)?;
        }
        "mesh_stiffness.cos" => spec.cos = numbers(path, value, MAX_HARMONICS)?,
        "mesh_stiffness.sin" => spec.sin = numbers(path, value, MAX_HARMONICS)?,
        "mesh_stiffness.table_phase" => spec.table_phase = numbers(path, value, MAX_TABLE_POINTS)?,
        "mesh_stiffness.table_k" => spec.table_k = numbers(path, value, MAX_TABLE_POINTS)?,
        "mesh_stiffness.file" => {
            let name = value.as_str().ok_or_else(|| ParamError::WrongType {
                key: path.into(),
                value: clip(&value.to_string()),
                expected: "a file name (string), relative to the parameter file".into(),
            })?;
            let full = match base_dir {
                Some(dir) => dir.join(name),
                None => Path::new(name).to_path_buf(),
            };
            let text = read_table_file(&full).map_err(|reason| {
                ParamError::Mesh(crate::mesh::MeshError {
                    key: path.into(),
                    value: clip(&full.display().to_string()),
                    why: format!("cannot read the stiffness table: {reason}"),
                })
            })?;
            let (phase, k) = PeriodicTable::read_csv(&text)?;
            spec.file = Some(name.to_string());
            spec.table_phase = phase;
            spec.table_k = k;
        }
        "transmission_error.amplitude" => {
            p.transmission_error.amplitude = numbers(path, value, MAX_HARMONICS - 1)?
        }
        "transmission_error.phase" => {
            p.transmission_error.phase = numbers(path, value, MAX_HARMONICS - 1)?
        }
        "mesh_stiffness.source" => {
            spec.file = Some(
                value
                    .as_str()
                    .ok_or_else(|| ParamError::WrongType {
                        key: path.into(),
                        value: clip(&value.to_string()),
                        expected: "a string".into(),
                    })?
                    .to_string(),
            );
        }
        "sdof.forcing" => match value.as_str() {
            Some(text) => set_forcing(p, path, text)?,
            None => {
                return Err(ParamError::WrongType {
                    key: path.into(),
                    value: clip(&value.to_string()),
                    expected: "\"te\" or \"force\"".into(),
                })
            }
        },
        _ => unreachable!("set_from_toml is called for LIST_KEYS only"),
    }
    Ok(())
}

/// A `--set` of a text key: only `mesh_stiffness.kind` is one (lists belong in the file).
pub fn set_from_text(p: &mut Params, path: &str, raw: &str) -> Result<(), ParamError> {
    if path == "mesh_stiffness.kind" {
        p.mesh_stiffness.kind = kind_of(path, raw.trim_matches('"'))?;
        Ok(())
    } else if path == "sdof.forcing" {
        set_forcing(p, path, raw.trim_matches('"'))
    } else {
        Err(ParamError::BadOverride {
            text: format!("{path}={}", clip(raw)),
            reason: format!("{path} is a list: set it in the parameter file"),
        })
    }
}

fn set_forcing(p: &mut Params, path: &str, text: &str) -> Result<(), ParamError> {
    use super::{ReducedModel, SdofForcing};
    let forcing = match text {
        "te" => SdofForcing::Te,
        "force" => SdofForcing::Force,
        _ => {
            return Err(ParamError::WrongType {
                key: path.into(),
                value: clip(text),
                expected: "\"te\" or \"force\"".into(),
            })
        }
    };
    match p.reduced.as_mut() {
        Some(ReducedModel::Sdof(s)) => {
            s.forcing = forcing;
            Ok(())
        }
        _ => Err(ParamError::Inconsistent(format!(
            "`{path}` is a key of the sdof model; this parameter set is not"
        ))),
    }
}

/// Largest table file read [bytes].
const MAX_TABLE_BYTES: u64 = 8_000_000;

fn read_table_file(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    if file.metadata().is_ok_and(|m| m.is_dir()) {
        return Err("it is a directory".into());
    }
    let mut bytes = Vec::new();
    file.take(MAX_TABLE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_TABLE_BYTES {
        return Err(format!(
            "it is larger than {} MB; a stiffness table is at most {MAX_TABLE_POINTS} lines",
            MAX_TABLE_BYTES / 1_000_000
        ));
    }
    String::from_utf8(bytes).map_err(|_| "it is not UTF-8 text".into())
}

fn list(xs: &[f64]) -> String {
    let items: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// The two tables in the file format, empty where they hold their defaults. A table read from
/// a file is written inline, so the text stands alone.
pub fn to_toml(p: &Params) -> String {
    let s = &p.mesh_stiffness;
    let mut lines = Vec::new();
    let kind = match s.kind {
        StiffnessKind::Constant => None,
        StiffnessKind::Fourier => Some("fourier"),
        StiffnessKind::Rectangular => Some("rectangular"),
        StiffnessKind::Table => Some("table"),
    };
    if let Some(kind) = kind {
        lines.push(format!("kind = \"{kind}\""));
    }
    if !s.cos.is_empty() || !s.sin.is_empty() {
        lines.push(format!("cos = {}\nsin = {}", list(&s.cos), list(&s.sin)));
    }
    // The numeric keys where they are not their defaults (a derived contact ratio is not the
    // file's: it follows from the geometry again).
    let defaults = super::OPTIONAL_KEYS;
    for (key, value) in [("contact_ratio", s.contact_ratio), ("phase", s.phase)] {
        let path = format!("mesh_stiffness.{key}");
        let default = defaults.iter().find(|(k, _)| *k == path).map(|(_, d)| *d);
        // Where the geometry is given, an explicit contact ratio is always written (left out,
        // it would follow from the geometry when the text is read again).
        let (derived, explicit_beside_geometry) = if key == "contact_ratio" {
            (p.from_geometry.contact_ratio, p.from_geometry.given)
        } else {
            (false, false)
        };
        if !derived
            && (default != Some(value)
                || s.kind == StiffnessKind::Rectangular
                || explicit_beside_geometry)
        {
            lines.push(format!("{key} = {value:?}"));
        }
    }
    if !s.table_phase.is_empty() || !s.table_k.is_empty() {
        if let Some(file) = &s.file {
            lines.push(format!("source = {file:?}"));
        }
        lines.push(format!(
            "table_phase = {}\ntable_k = {}",
            list(&s.table_phase),
            list(&s.table_k)
        ));
    }
    let mut out = String::new();
    if !lines.is_empty() {
        out.push_str(&format!("\n[mesh_stiffness]\n{}\n", lines.join("\n")));
    }
    let te = &p.transmission_error;
    if !te.amplitude.is_empty() || !te.phase.is_empty() {
        out.push_str(&format!(
            "\n[transmission_error]\namplitude = {}\nphase = {}\n",
            list(&te.amplitude),
            list(&te.phase)
        ));
    }
    out
}

impl Params {
    /// Where the mesh stiffness comes from, in words (`gearscope stiffness`, the figure).
    pub fn stiffness_source(&self) -> String {
        let spec = &self.mesh_stiffness;
        let source = match spec.kind {
            StiffnessKind::Constant => "constant: mesh.km".to_string(),
            StiffnessKind::Fourier => format!(
                "fourier: {} harmonics relative to the mean mesh.km",
                spec.cos.len().max(spec.sin.len())
            ),
            StiffnessKind::Rectangular => format!(
                "rectangular: contact ratio {}{}, double-pair zone centred at {} cycles; mean = contact ratio × single-pair stiffness",
                spec.contact_ratio,
                if self.from_geometry.contact_ratio {
                    " (from the geometry)"
                } else {
                    ""
                },
                spec.phase
            ),
            StiffnessKind::Table => format!(
                "table: {} points{}, periodic monotone cubic Hermite (Fritsch–Carlson), scaled to the mean mesh.km",
                spec.table_phase.len(),
                spec.file
                    .as_deref()
                    .map(|f| format!(" from {f}"))
                    .unwrap_or_default()
            ),
        };
        if self.from_geometry.km {
            format!("{source}; mean from the geometry (ISO 6336-1 c_γα × face width)")
        } else {
            source
        }
    }
}
