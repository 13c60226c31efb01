//! The parameter file read and written: the TOML's sections and keys (every key of
//! [`FIELDS`] once, the optional ones and the geometry's where they may be left out, the mesh
//! tables' lists, a reduced model's table), and the set written back the same way.

use super::*;

impl Params {
    /// [`Params::from_toml_str`], reading a stiffness table file relative to `base_dir`.
    pub fn from_toml_str_in(
        text: &str,
        base_dir: Option<&std::path::Path>,
    ) -> Result<Params, ParamError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ParamError::Toml(clip_lines(&e.to_string())))?;
        check_float_literals(text)?;
        let reduced: Vec<&str> = ["sdof", "duffing"]
            .into_iter()
            .filter(|s| table.contains_key(*s))
            .collect();
        if reduced.len() > 1 {
            return Err(ParamError::Inconsistent(
                "a parameter set is one model: [sdof] or [duffing], not both".into(),
            ));
        }
        if let Some(&model) = reduced.first() {
            if let Some(section) = GEAR_SECTIONS.iter().find(|s| table.contains_key(**s)) {
                let key = table[*section]
                    .as_table()
                    .and_then(|t| t.keys().next().cloned())
                    .map(|k| format!("{section}.{k}"))
                    .unwrap_or_else(|| format!("[{section}]"));
                return Err(ParamError::Inconsistent(format!(
                    "`{key}` is a key of the 4-DOF gear pair, but this file is the {model} model \
                     ([{model}]), which takes only [{model}], [mesh_stiffness] and \
                     [transmission_error]"
                )));
            }
        }
        // Start from a placeholder and fill every field; missing ones are reported below.
        let mut p = Params::zeroed();
        if let Some(&model) = reduced.first() {
            p.reduced = Some(reduced_placeholder(model));
        }
        let mut seen = vec![false; FIELDS.len()];
        for (section, body) in &table {
            if !SECTIONS.contains(&section.as_str()) {
                return Err(ParamError::UnknownSection {
                    section: clip(section),
                });
            }
            let body = body.as_table().ok_or_else(|| ParamError::WrongType {
                key: clip(section),
                value: clip(&body.to_string()),
                expected: "a [section] table".into(),
            })?;
            for (key, value) in body {
                let path = format!("{section}.{key}");
                if mesh_tables::is_list_key(&path) {
                    mesh_tables::set_from_toml(&mut p, &path, value, base_dir)?;
                    continue;
                }
                let Some(idx) = FIELDS.iter().position(|s| s.key == path) else {
                    return Err(unknown_key(&clip(&path)));
                };
                let v = toml_value(&FIELDS[idx], value)?;
                p.set_value(&path, v)?;
                seen[idx] = true;
            }
        }
        let present = |key: &str| {
            FIELDS
                .iter()
                .position(|s| s.key == key)
                .is_some_and(|i| seen[i])
        };
        if let Some(model) = p.reduced {
            let section = model.section();
            let prefix = format!("{section}.");
            if let Some(spec) = FIELDS
                .iter()
                .find(|s| s.key.starts_with(&prefix) && !present(s.key))
            {
                return Err(ParamError::Missing {
                    key: spec.key.into(),
                    doc: spec.doc(),
                });
            }
            let p = model_of(&p).equivalent(&p);
            p.validate()?;
            return Ok(p);
        }
        let given = GEOMETRY_SWITCH_KEYS.iter().any(|k| present(k))
            || (!present("gear.rb1") && !present("gear.rb2"));
        p.from_geometry = FromGeometry {
            given,
            km: given && !present("mesh.km"),
            contact_ratio: given && !present("mesh_stiffness.contact_ratio"),
        };
        let optional = |key: &str| {
            OPTIONAL_KEYS.iter().any(|(k, _)| *k == key)
                || (given && GEOMETRY_KEYS.contains(&key))
                || is_reduced_key(key)
        };
        if let Some(idx) = (0..FIELDS.len()).find(|&i| !seen[i] && !optional(FIELDS[i].key)) {
            return Err(ParamError::Missing {
                key: FIELDS[idx].key.into(),
                doc: FIELDS[idx].doc(),
            });
        }
        // Values a file gives beside the geometry must be the geometry's.
        let explicit: Vec<(&str, f64)> = [
            "gear.rb1",
            "gear.rb2",
            "mesh.km",
            "mesh_stiffness.contact_ratio",
        ]
        .into_iter()
        .filter(|k| given && present(k) && *k != "mesh.km")
        .filter_map(|k| Some((k, p.get(k)?.as_f64())))
        .collect();
        p.derive_from_geometry()?;
        for (key, value) in explicit {
            p.check_agrees_with_geometry(key, value)?;
        }
        p.validate()?;
        Ok(p)
    }

    /// Writes the set back in the file format (sections and keys of `FIELDS`).
    pub fn to_toml_string(&self) -> String {
        if let Some(model) = self.reduced {
            return reduced_toml(self, model);
        }
        let mut out = String::new();
        let mut current = "";
        let from = self.from_geometry;
        let written = |key: &str| {
            if key.starts_with("mesh_stiffness.") || is_reduced_key(key) {
                return false; // with the table's other keys, below; a gear pair has no others
            }
            if (key == "gear.rb1" || key == "gear.rb2") && from.given {
                return false;
            }
            if key == "mesh.km" && from.km {
                return false;
            }
            let default = OPTIONAL_KEYS
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, d)| *d);
            match default {
                Some(d) => from.given || self.get(key).map(|v| v.as_f64()) != Some(d),
                None => true,
            }
        };
        for spec in FIELDS.iter().filter(|s| written(s.key)) {
            let (section, key) = spec.key.split_once('.').unwrap_or(("", spec.key));
            if section != current {
                if !current.is_empty() {
                    out.push('\n');
                }
                out.push_str(&format!("[{section}]\n"));
                current = section;
            }
            let value = match self.get(spec.key) {
                Some(Value::Float(x)) => format!("{x:?}"),
                Some(v) => v.to_string(),
                None => continue,
            };
            out.push_str(&format!("{key} = {value:<24} # {}\n", spec.doc()));
        }
        out.push_str(&mesh_tables::to_toml(self));
        out
    }
}
