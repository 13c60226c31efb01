//! What follows from the gear geometry (`docs/MODEL.md` §8) and which keys may be set: the
//! geometry's base radii, mean mesh stiffness and contact ratio, held against values a file
//! gives beside it.

use super::{echo_f64, is_reduced_key, ParamError, Params, GEAR_SECTIONS, GEOMETRY_SWITCH_KEYS};
use crate::geometry::GearGeometry;

impl Params {
    /// The gear geometry of the `[gear]` table.
    pub fn geometry(&self) -> GearGeometry {
        let g = &self.gear;
        GearGeometry {
            z1: g.z1,
            z2: g.z2,
            module_m: g.module,
            pressure_angle_rad: g.pressure_angle,
            face_width_m: g.face_width,
            addendum_coef: g.addendum_coef,
            dedendum_coef: g.dedendum_coef,
            shift1: g.shift1,
            shift2: g.shift2,
        }
    }

    /// Sets what follows from the geometry (base radii, and the mean mesh stiffness and the
    /// contact ratio where the file left them out) from the `[gear]` table; a reduced model's
    /// equivalent gear pair from its table.
    pub(super) fn derive_from_geometry(&mut self) -> Result<(), ParamError> {
        if let Some(model) = self.reduced {
            *self = model.equivalent(self);
            return Ok(());
        }
        let from = self.from_geometry;
        if !from.given {
            return Ok(());
        }
        let report = self.geometry().derived()?;
        self.gear.rb1 = report.base_radius_m[0];
        self.gear.rb2 = report.base_radius_m[1];
        if from.km {
            self.mesh.km = report.mesh_stiffness_n_per_m;
        }
        if from.contact_ratio {
            self.mesh_stiffness.contact_ratio = report.contact_ratio;
        }
        Ok(())
    }

    /// A value a file gave explicitly beside the geometry, held against the geometry's. The
    /// mean mesh stiffness may be the user's own (it overrides the ISO estimate).
    pub(super) fn check_agrees_with_geometry(
        &self,
        key: &str,
        given: f64,
    ) -> Result<(), ParamError> {
        let report = self.geometry().derived()?;
        let (derived, rel) = match key {
            "gear.rb1" => (report.base_radius_m[0], 1e-6),
            "gear.rb2" => (report.base_radius_m[1], 1e-6),
            "mesh_stiffness.contact_ratio"
                if self.mesh_stiffness.kind == crate::mesh::StiffnessKind::Rectangular =>
            {
                (report.contact_ratio, 1e-3)
            }
            _ => return Ok(()),
        };
        if ((given - derived) / derived).abs() <= rel {
            Ok(())
        } else {
            Err(ParamError::Inconsistent(format!(
                "`{key}` = {} but the gear geometry ([gear] z1, z2, module, pressure_angle, \
                 addendum_coef, dedendum_coef, shift1, shift2) gives {} (`gearscope geometry`); \
                 leave `{key}` out or make the geometry agree",
                echo_f64(given),
                echo_f64(derived)
            )))
        }
    }

    /// A value that follows from the geometry cannot be set on its own, nor a gear-pair key of
    /// a reduced model, nor a reduced model's key of a gear pair.
    pub(super) fn check_settable(&self, path: &str) -> Result<(), ParamError> {
        let section = path.split_once('.').map(|(s, _)| s).unwrap_or("");
        match self.reduced {
            Some(model) if GEAR_SECTIONS.contains(&section) => {
                return Err(ParamError::Inconsistent(format!(
                    "`{path}` is a key of the 4-DOF gear pair; this parameter set is the {0} \
                     model: set its [{0}] keys",
                    model.section()
                )));
            }
            Some(model) if is_reduced_key(path) && section != model.section() => {
                return Err(ParamError::Inconsistent(format!(
                    "`{path}` is a key of the {section} model; this parameter set is the {}",
                    model.section()
                )));
            }
            None if is_reduced_key(path) => {
                return Err(ParamError::Inconsistent(format!(
                    "`{path}` is a key of the {section} model (`--model {section}`, e.g. \
                     `--preset ks1990`); this parameter set is the 4-DOF gear pair"
                )));
            }
            _ => {}
        }
        let from = self.from_geometry;
        let derived = match path {
            "gear.rb1" | "gear.rb2" => from.given,
            "mesh.km" => from.km,
            "mesh_stiffness.contact_ratio" => from.contact_ratio,
            _ => false,
        };
        if derived {
            return Err(ParamError::Inconsistent(format!(
                "`{path}` follows from the gear geometry of this set ([gear] z1, z2, module, \
                 pressure_angle, addendum_coef, dedendum_coef, shift1, shift2): change those, \
                 or give `{path}` in a file without them"
            )));
        }
        Ok(())
    }

    /// Naming a tooth-geometry key (`--set gear.shift1=…`) gives the geometry, as it does in
    /// a file: from then on the base radii follow from it, which they must already agree with.
    pub(super) fn give_geometry_if_named(&mut self, path: &str) -> Result<(), ParamError> {
        if !GEOMETRY_SWITCH_KEYS.contains(&path)
            || self.from_geometry.given
            || self.reduced.is_some()
        {
            return Ok(());
        }
        let (rb1, rb2) = (self.gear.rb1, self.gear.rb2);
        self.from_geometry.given = true;
        self.check_agrees_with_geometry("gear.rb1", rb1)?;
        self.check_agrees_with_geometry("gear.rb2", rb2)?;
        let eps = self.mesh_stiffness.contact_ratio;
        self.check_agrees_with_geometry("mesh_stiffness.contact_ratio", eps)
    }
}
