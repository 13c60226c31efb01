//! The Jacobian of the equations of motion (the 2-DOF model's is the 4-DOF one's with the
//! lateral rows and columns zero), written out term by term from
//! `mod.rs` (`tests/equations_agree.rs` holds them against differences of the equations).

use super::*;

/// The branch of the backlash function that `branch` (or δ itself) selects: (f'(δ), whether
/// the mesh damping acts).
pub(super) fn branch_slopes(
    delta: f64,
    b: f64,
    damping_in_gap: bool,
    branch: Option<Contact>,
) -> (f64, bool) {
    let piece = branch.unwrap_or(Contact::of(delta, b));
    let contact = piece.in_contact();
    (if contact { 1.0 } else { 0.0 }, damping_in_gap || contact)
}

impl LateralTorsionalModel {
    /// The Jacobian with the lateral coordinates live (LATERAL) or frozen at 0.
    pub(super) fn analytic_jacobian<const LATERAL: bool>(
        &self,
        t: f64,
        q: &[f64; 4],
        v: &[f64; 4],
        branch: Option<Contact>,
    ) -> Jacobian {
        let (q, v) = (
            &lateral_or_frozen::<LATERAL>(q),
            &lateral_or_frozen::<LATERAL>(v),
        );
        let ex = self.forcing.at(t);
        let ang = Angles::at(t, q, &self.forcing);
        let e = self.equations::<LATERAL>(&ex, &ang, q, v, branch);
        let (s1, c1, s2, c2) = (ang.sin1, ang.cos1, ang.sin2, ang.cos2);
        let (pd1, pd2) = (self.forcing.omega1 + v[1], self.forcing.omega2 + v[3]);
        let (slope, damped) = branch_slopes(e.delta, self.b, self.mesh_damping_in_backlash, branch);
        let cm = if damped { self.cm } else { 0.0 };
        let unit = |k: usize| -> [f64; 4] { std::array::from_fn(|i| f64::from(u8::from(i == k))) };
        let add = |a: [f64; 4], b: [f64; 4], ka: f64, kb: f64| -> [f64; 4] {
            std::array::from_fn(|i| ka * a[i] + kb * b[i])
        };
        // δ and δ' in q and q̇.
        let d_dq = [
            1.0,
            self.rb1 - self.rho1 * c1,
            -1.0,
            -(self.rb2 - self.rho2 * c2),
        ];
        let mut ddot_dq = [0.0; 4];
        ddot_dq[1] = self.rho1 * pd1 * s1;
        ddot_dq[3] = -self.rho2 * pd2 * s2;
        let ddot_dv = d_dq;
        // F_m = c δ' + k_m f(δ).
        let stiffness = self.km * ex.stiffness_rel * slope + 3.0 * self.k_cubic * e.delta * e.delta;
        let fq = add(ddot_dq, d_dq, cm, stiffness);
        let fv = add(ddot_dv, [0.0; 4], cm, 0.0);
        let fm = e.mesh_force;
        // p1, p2: bearing-side forces.
        let p1 = -self.cs1 * v[0] - self.ks1 * q[0] - fm - self.m1 * self.g;
        let p2 = -self.cs2 * v[2] - self.ks2 * q[2] + fm - self.m2 * self.g;
        let p1q = add(unit(0), fq, -self.ks1, -1.0);
        let p1v = add(unit(0), fv, -self.cs1, -1.0);
        let p2q = add(unit(2), fq, -self.ks2, 1.0);
        let p2v = add(unit(2), fv, -self.cs2, 1.0);
        let (rc1, rc2) = (self.rho1 * c1, self.rho2 * c2);
        let rc1q = add(unit(1), [0.0; 4], -self.rho1 * s1, 0.0);
        let rc2q = add(unit(3), [0.0; 4], -self.rho2 * s2, 0.0);
        let grav = if self.gravity_at_mass_center {
            1.0
        } else {
            0.0
        };
        let (th1, th2) = (e.accel[1], e.accel[3]);
        // θ̈1 J1 = T_d − c_t1 θ̇1 − k_t1 θ1 − (rb1 − rc1) F_m + G m1 g rc1 + rc1 p1.
        let n1q: [f64; 4] = std::array::from_fn(|k| {
            -self.kt1 * unit(1)[k] + rc1q[k] * fm - (self.rb1 - rc1) * fq[k]
                + grav * self.m1 * self.g * rc1q[k]
                + rc1q[k] * p1
                + rc1 * p1q[k]
        });
        let n1v: [f64; 4] = std::array::from_fn(|k| {
            -self.ct1 * unit(1)[k] - (self.rb1 - rc1) * fv[k] + rc1 * p1v[k]
        });
        let n2q: [f64; 4] = std::array::from_fn(|k| {
            -self.kt2 * unit(3)[k] - rc2q[k] * fm
                + (self.rb2 - rc2) * fq[k]
                + grav * self.m2 * self.g * rc2q[k]
                + rc2q[k] * p2
                + rc2 * p2q[k]
        });
        let n2v: [f64; 4] = std::array::from_fn(|k| {
            -self.ct2 * unit(3)[k] + (self.rb2 - rc2) * fv[k] + rc2 * p2v[k]
        });
        let th1q = n1q.map(|x| x * self.inv_j1);
        let th1v = n1v.map(|x| x * self.inv_j1);
        let th2q = n2q.map(|x| x * self.inv_j2);
        let th2v = n2v.map(|x| x * self.inv_j2);
        // ÿ1 = p1/m1 + rc1 θ̈1 − ρ1 sin φ1 φ̇1².
        let y1q: [f64; 4] = std::array::from_fn(|k| {
            p1q[k] * self.inv_m1 + rc1q[k] * th1 + rc1 * th1q[k]
                - self.rho1 * c1 * pd1 * pd1 * unit(1)[k]
        });
        let y1v: [f64; 4] = std::array::from_fn(|k| {
            p1v[k] * self.inv_m1 + rc1 * th1v[k] - 2.0 * self.rho1 * s1 * pd1 * unit(1)[k]
        });
        let y2q: [f64; 4] = std::array::from_fn(|k| {
            p2q[k] * self.inv_m2 + rc2q[k] * th2 + rc2 * th2q[k]
                - self.rho2 * c2 * pd2 * pd2 * unit(3)[k]
        });
        let y2v: [f64; 4] = std::array::from_fn(|k| {
            p2v[k] * self.inv_m2 + rc2 * th2v[k] - 2.0 * self.rho2 * s2 * pd2 * unit(3)[k]
        });
        let mut jac = Jacobian {
            dq: [y1q, th1q, y2q, th2q],
            dv: [y1v, th1v, y2v, th2v],
        };
        if !LATERAL {
            // Frozen lateral coordinates: they neither move nor act.
            for m in [&mut jac.dq, &mut jac.dv] {
                m[0] = [0.0; 4];
                m[2] = [0.0; 4];
                for row in m.iter_mut() {
                    row[0] = 0.0;
                    row[2] = 0.0;
                }
            }
        }
        jac
    }
}
