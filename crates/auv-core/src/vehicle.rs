//! The 6-DOF rigid-body vehicle in water (Fossen 2011, ch. 6-8; the project's
//! `docs/vehicle-model.md`):
//!
//! ```text
//! M nu_dot = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta) + M_A nu_c_dot
//! M = M_RB + M_A,   nu_r = nu - nu_c
//! ```
//!
//! with the rigid-body mass `M_RB` (Fossen eq. 3.44), its Coriolis term in the
//! linear-velocity-independent form (eq. 3.63), diagonal added mass with its Coriolis term at
//! the relative velocity (eq. 6.43), linear plus quadratic damping per axis, and the restoring
//! forces of weight and buoyancy (eq. 4.6). [`VehicleParams`] holds the published numbers and
//! checks them; [`VehicleModel`] holds what is precomputed from them (`M`, `M^-1`, `I_o`, `W`, `B`).

use crate::frames::{skew, EulerTrig};
use crate::{Matrix3, Matrix6, Vector3, Vector6};

/// A parameter that is not physically possible, naming the vehicle-file key it came from.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct ParamError {
    /// The key in the vehicle file (e.g. `mass_kg`, `inertia_kgm2`).
    pub key: String,
    /// Why the value is rejected.
    pub reason: String,
}

impl ParamError {
    /// A rejection of `key` for `reason`.
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            reason: reason.into(),
        }
    }
}

/// Hydrodynamic and rigid-body parameters of a vehicle, as in the vehicle file
/// (`docs/vehicle-model.md`, "Vehicle parameter file"). Build a [`VehicleModel`] from it.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    /// Vehicle name.
    pub name: String,
    /// Dry mass `m` (kg), > 0.
    pub mass_kg: f64,
    /// Gravity `g` (m/s^2), > 0.
    pub gravity_mps2: f64,
    /// Water density `rho` (kg/m^3), > 0.
    pub water_density_kgpm3: f64,
    /// Displaced volume `V` (m^3), > 0; buoyancy `B = rho g V`.
    pub displaced_volume_m3: f64,
    /// Centre of gravity in the body frame (m).
    pub r_g_m: Vector3,
    /// Centre of buoyancy in the body frame (m).
    pub r_b_m: Vector3,
    /// Inertia about the centre of gravity `I_g` (kg m^2), symmetric positive definite.
    pub inertia_kgm2: Matrix3,
    /// Added mass `A1..A6` (kg, kg m^2): `M_A = diag(A)`, Fossen's `X_udot = -A1`, ...
    pub added_mass: Vector6,
    /// Linear damping `Dl_i` (N s/m, N m s/rad), >= 0.
    pub linear_damping: Vector6,
    /// Quadratic damping `Dq_i` (N s^2/m^2, N m s^2/rad^2), >= 0.
    pub quadratic_damping: Vector6,
}

fn check_positive(key: &str, v: f64) -> Result<(), ParamError> {
    if !v.is_finite() {
        return Err(ParamError::new(
            key,
            format!("must be a finite number, got {v}"),
        ));
    }
    if v <= 0.0 {
        return Err(ParamError::new(key, format!("must be > 0, got {v}")));
    }
    let (max, unit) = max_abs(key);
    if v > max {
        return Err(ParamError::new(
            key,
            format!("{v:e} is beyond the bound {max:e} {unit}"),
        ));
    }
    Ok(())
}

fn check_finite_all(key: &str, values: &[f64]) -> Result<(), ParamError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(ParamError::new(
            key,
            format!("element {} must be a finite number, got {}", i, values[i]),
        )),
        None => check_max_all(key, values),
    }
}

/// Bounds no vehicle reaches, by parameter: beyond them the arithmetic of the model (products
/// of masses, speeds and damping) leaves what `f64` carries honestly.
fn max_abs(key: &str) -> (f64, &'static str) {
    match key {
        "mass_kg" => (1e6, "kg (a thousand tonnes)"),
        "gravity_mps2" => (100.0, "m/s^2"),
        "water_density_kgpm3" => (1e4, "kg/m^3"),
        "displaced_volume_m3" => (1e3, "m^3"),
        "r_g_m" | "r_b_m" => (100.0, "m"),
        _ => (1e9, "(no vehicle's parameter is larger)"),
    }
}

fn check_max_all(key: &str, values: &[f64]) -> Result<(), ParamError> {
    let (max, unit) = max_abs(key);
    match values.iter().position(|v| v.abs() > max) {
        Some(i) => Err(ParamError::new(
            key,
            format!(
                "element {i} = {:e} is beyond the bound {max:e} {unit}",
                values[i]
            ),
        )),
        None => Ok(()),
    }
}

fn check_nonnegative_all(key: &str, values: &[f64]) -> Result<(), ParamError> {
    check_finite_all(key, values)?;
    match values.iter().position(|v| *v < 0.0) {
        Some(i) => Err(ParamError::new(
            key,
            format!("element {} must be >= 0, got {}", i, values[i]),
        )),
        None => Ok(()),
    }
}

impl VehicleParams {
    /// Checks that every number is finite and physically possible: mass, gravity, density and
    /// volume > 0; inertia symmetric positive definite; added mass > 0; damping >= 0; and the
    /// total mass matrix `M = M_RB + M_A` positive definite.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("mass_kg", self.mass_kg)?;
        check_positive("gravity_mps2", self.gravity_mps2)?;
        check_positive("water_density_kgpm3", self.water_density_kgpm3)?;
        check_positive("displaced_volume_m3", self.displaced_volume_m3)?;
        check_finite_all("r_g_m", self.r_g_m.as_slice())?;
        check_finite_all("r_b_m", self.r_b_m.as_slice())?;
        check_finite_all("inertia_kgm2", self.inertia_kgm2.as_slice())?;
        let i = &self.inertia_kgm2;
        let asym = (i - i.transpose()).abs().max();
        if asym > 1e-12 * i.abs().max().max(1.0) {
            return Err(ParamError::new(
                "inertia_kgm2",
                format!("must be symmetric, differs from its transpose by {asym}"),
            ));
        }
        if i.cholesky().is_none() {
            return Err(ParamError::new(
                "inertia_kgm2",
                "must be positive definite (a physical inertia about the centre of gravity)",
            ));
        }
        check_finite_all("added_mass", self.added_mass.as_slice())?;
        if let Some(k) = self.added_mass.iter().position(|a| *a <= 0.0) {
            return Err(ParamError::new(
                "added_mass",
                format!("element {k} must be > 0, got {}", self.added_mass[k]),
            ));
        }
        check_nonnegative_all("linear_damping", self.linear_damping.as_slice())?;
        check_nonnegative_all("quadratic_damping", self.quadratic_damping.as_slice())?;
        let m = self.rigid_body_mass() + Matrix6::from_diagonal(&self.added_mass);
        if m.cholesky().is_none() {
            return Err(ParamError::new(
                "added_mass",
                "the mass matrix M = M_RB + M_A is not positive definite",
            ));
        }
        Ok(())
    }

    /// Inertia about the body origin, `I_o = I_g - m S(r_g)^2` (Fossen 2011, eq. 3.36).
    pub fn inertia_origin(&self) -> Matrix3 {
        let s = skew(&self.r_g_m);
        self.inertia_kgm2 - self.mass_kg * s * s
    }

    /// Rigid-body mass matrix `M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]]` (Fossen 2011, eq. 3.44).
    pub fn rigid_body_mass(&self) -> Matrix6 {
        let m = self.mass_kg;
        let s = skew(&self.r_g_m);
        let mut mrb = Matrix6::zeros();
        mrb.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        mrb.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * s));
        mrb.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * s));
        mrb.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_origin());
        mrb
    }
}

/// A vehicle ready to simulate: the parameters and the matrices computed once from them.
#[derive(Clone, Debug)]
pub struct VehicleModel {
    params: VehicleParams,
    inertia_origin: Matrix3,
    mass: Matrix6,
    mass_inv: Matrix6,
    /// The diagonal of `M^-1` when `M^-1` is diagonal (a vehicle whose centre of gravity is at
    /// the origin, like the BlueROV2): then `M^-1 rhs` is 6 products instead of 36 (the
    /// others multiply zeros, so the result is the same).
    mass_inv_diagonal: Option<Vector6>,
    weight_n: f64,
    buoyancy_n: f64,
}

impl VehicleModel {
    /// Validates `params` and precomputes `M`, `M^-1`, `I_o`, `W = m g`, `B = rho g V`.
    pub fn new(params: VehicleParams) -> Result<Self, ParamError> {
        params.validate()?;
        let mass = params.rigid_body_mass() + Matrix6::from_diagonal(&params.added_mass);
        let mass_inv = mass
            .cholesky()
            .map(|c| c.inverse())
            .ok_or_else(|| ParamError::new("added_mass", "M is not invertible"))?;
        Ok(Self {
            inertia_origin: params.inertia_origin(),
            weight_n: params.mass_kg * params.gravity_mps2,
            buoyancy_n: params.water_density_kgpm3
                * params.gravity_mps2
                * params.displaced_volume_m3,
            mass,
            mass_inv_diagonal: (0..6)
                .all(|i| (0..6).all(|j| i == j || mass_inv[(i, j)] == 0.0))
                .then(|| mass_inv.diagonal()),
            mass_inv,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }
    /// Total mass matrix `M = M_RB + M_A`.
    pub fn mass_matrix(&self) -> &Matrix6 {
        &self.mass
    }
    /// `M^-1`.
    pub fn mass_matrix_inverse(&self) -> &Matrix6 {
        &self.mass_inv
    }
    /// Weight `W = m g` (N).
    pub fn weight_n(&self) -> f64 {
        self.weight_n
    }
    /// Buoyancy `B = rho g V` (N).
    pub fn buoyancy_n(&self) -> f64 {
        self.buoyancy_n
    }

    /// Rigid-body Coriolis and centripetal forces `C_RB(nu) nu`
    /// `= [m (w x v1 + w x (w x r_g)); w x (I_o w) + m r_g x (w x v1)]` (Fossen 2011, eq. 3.63).
    #[inline]
    pub fn coriolis_rigid_body(&self, nu: &Vector6) -> Vector6 {
        let m = self.params.mass_kg;
        let rg = &self.params.r_g_m;
        let v1 = nu.fixed_rows::<3>(0).into_owned();
        let w = nu.fixed_rows::<3>(3).into_owned();
        let wxv = w.cross(&v1);
        let iw = w.cross(&(self.inertia_origin * w));
        if *rg == Vector3::zeros() {
            // The centre of gravity at the origin (the BlueROV2): the terms in r_g vanish.
            return stack(&(m * wxv), &iw);
        }
        let lin = m * (wxv + w.cross(&w.cross(rg)));
        let ang = iw + m * rg.cross(&wxv);
        stack(&lin, &ang)
    }

    /// Added-mass Coriolis forces at the relative velocity, `C_A(nu_r) nu_r`
    /// `= [w x (A11 v1r); v1r x (A11 v1r) + w x (A22 w)]` (Fossen 2011, eq. 6.43, diagonal `M_A`).
    #[inline]
    pub fn coriolis_added_mass(&self, nu_r: &Vector6) -> Vector6 {
        let a = &self.params.added_mass;
        let v1 = nu_r.fixed_rows::<3>(0).into_owned();
        let w = nu_r.fixed_rows::<3>(3).into_owned();
        let a11v = Vector3::new(a[0] * v1.x, a[1] * v1.y, a[2] * v1.z);
        let a22w = Vector3::new(a[3] * w.x, a[4] * w.y, a[5] * w.z);
        stack(&w.cross(&a11v), &(v1.cross(&a11v) + w.cross(&a22w)))
    }

    /// Damping `(D(nu_r) nu_r)_i = (Dl_i + Dq_i |nu_r,i|) nu_r,i`.
    #[inline]
    pub fn damping(&self, nu_r: &Vector6) -> Vector6 {
        let p = &self.params;
        Vector6::from_fn(|i, _| {
            (p.linear_damping[i] + p.quadratic_damping[i] * nu_r[i].abs()) * nu_r[i]
        })
    }

    /// Restoring forces and moments of weight and buoyancy `g(eta)` (Fossen 2011, eq. 4.6).
    #[inline]
    pub fn restoring(&self, e: &EulerTrig) -> Vector6 {
        let (w, b) = (self.weight_n, self.buoyancy_n);
        let (rg, rb) = (&self.params.r_g_m, &self.params.r_b_m);
        let wb = w - b;
        let xm = rg.x * w - rb.x * b;
        let ym = rg.y * w - rb.y * b;
        let zm = rg.z * w - rb.z * b;
        Vector6::new(
            wb * e.sth,
            -wb * e.cth * e.sphi,
            -wb * e.cth * e.cphi,
            -ym * e.cth * e.cphi + zm * e.cth * e.sphi,
            zm * e.sth + xm * e.cth * e.cphi,
            -xm * e.cth * e.sphi - ym * e.sth,
        )
    }

    /// Body acceleration `nu_dot = M^-1 (tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r
    /// - g(eta) + M_A nu_c_dot)`, given `nu`, `nu_r = nu - nu_c` and `nu_c_dot`.
    #[inline]
    pub fn acceleration(
        &self,
        e: &EulerTrig,
        nu: &Vector6,
        nu_r: &Vector6,
        nu_c_dot: &Vector6,
        tau: &Vector6,
    ) -> Vector6 {
        let added = nu_c_dot.component_mul(&self.params.added_mass);
        let rhs = tau
            - self.coriolis_rigid_body(nu)
            - self.coriolis_added_mass(nu_r)
            - self.damping(nu_r)
            - self.restoring(e)
            + added;
        match &self.mass_inv_diagonal {
            Some(d) if rhs.iter().all(|v| v.is_finite()) => rhs.component_mul(d),
            _ => self.mass_inv * rhs,
        }
    }

    /// Kinetic energy `1/2 nu^T M nu` (J).
    pub fn kinetic_energy_j(&self, nu: &Vector6) -> f64 {
        0.5 * nu.dot(&(self.mass * nu))
    }
}

/// `[a; b]` as a 6-vector.
#[inline]
pub fn stack(a: &Vector3, b: &Vector3) -> Vector6 {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    pub(crate) fn test_params() -> VehicleParams {
        VehicleParams {
            name: "test".into(),
            mass_kg: 13.5,
            gravity_mps2: 9.81,
            water_density_kgpm3: 1000.0,
            displaced_volume_m3: 0.0134,
            r_g_m: Vector3::new(0.01, -0.02, 0.03),
            r_b_m: Vector3::new(0.0, 0.0, -0.01),
            inertia_kgm2: Matrix3::new(0.26, 0.01, 0.0, 0.01, 0.23, 0.0, 0.0, 0.0, 0.37),
            added_mass: Vector6::new(6.36, 7.12, 18.68, 0.189, 0.135, 0.222),
            linear_damping: Vector6::new(13.7, 0.0, 33.0, 0.0, 0.8, 0.0),
            quadratic_damping: Vector6::new(141.0, 217.0, 190.0, 1.19, 0.47, 1.5),
        }
    }

    #[test]
    fn rejects_impossible_parameters() {
        let mut p = test_params();
        p.mass_kg = -1.0;
        assert_eq!(p.validate().unwrap_err().key, "mass_kg");
        let mut p = test_params();
        p.inertia_kgm2[(0, 1)] = 0.5;
        assert_eq!(p.validate().unwrap_err().key, "inertia_kgm2");
        let mut p = test_params();
        p.inertia_kgm2 = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        assert!(p
            .validate()
            .unwrap_err()
            .reason
            .contains("positive definite"));
        let mut p = test_params();
        p.quadratic_damping[2] = -3.0;
        assert_eq!(p.validate().unwrap_err().key, "quadratic_damping");
        let mut p = test_params();
        p.linear_damping[0] = f64::NAN;
        assert_eq!(p.validate().unwrap_err().key, "linear_damping");
        let mut p = test_params();
        p.displaced_volume_m3 = f64::INFINITY;
        assert_eq!(p.validate().unwrap_err().key, "displaced_volume_m3");
        assert!(test_params().validate().is_ok());
    }

    fn vec6() -> impl Strategy<Value = Vector6> {
        prop::array::uniform6(-2.0f64..2.0).prop_map(Vector6::from)
    }

    proptest! {
        /// Coriolis forces do no work: nu^T C_RB(nu) nu = 0 and nu_r^T C_A(nu_r) nu_r = 0
        /// (skew-symmetric parametrizations, Fossen 2011 Property 3.2 and 6.2).
        #[test]
        fn coriolis_terms_do_no_work(nu in vec6()) {
            let m = VehicleModel::new(test_params()).unwrap();
            let scale = 1.0 + nu.norm_squared() * 100.0;
            prop_assert!(nu.dot(&m.coriolis_rigid_body(&nu)).abs() < 1e-12 * scale);
            prop_assert!(nu.dot(&m.coriolis_added_mass(&nu)).abs() < 1e-12 * scale);
        }

        /// C_RB(nu) nu from eq. 3.63 equals the matrix form of Fossen eq. 3.57 with M_RB.
        #[test]
        fn coriolis_matches_matrix_form(nu in vec6()) {
            let p = test_params();
            let m = VehicleModel::new(p.clone()).unwrap();
            let mrb = p.rigid_body_mass();
            let m11 = mrb.fixed_view::<3, 3>(0, 0).into_owned();
            let m12 = mrb.fixed_view::<3, 3>(0, 3).into_owned();
            let m21 = mrb.fixed_view::<3, 3>(3, 0).into_owned();
            let m22 = mrb.fixed_view::<3, 3>(3, 3).into_owned();
            let v1 = nu.fixed_rows::<3>(0).into_owned();
            let w = nu.fixed_rows::<3>(3).into_owned();
            let a = m11 * v1 + m12 * w;
            let b = m21 * v1 + m22 * w;
            // Fossen eq. 3.57 form: C(nu) nu = [ -S(a) w ; -S(a) v1 - S(b) w ]
            let lin = -skew(&a) * w;
            let ang = -skew(&a) * v1 - skew(&b) * w;
            let expected = stack(&lin, &ang);
            // The two agree exactly (by the Jacobi identity on r_g, w, v1).
            let got = m.coriolis_rigid_body(&nu);
            prop_assert!((got - expected).norm() < 1e-9 * (1.0 + nu.norm_squared()),
                "{got} vs {expected}");
        }
    }

    #[test]
    fn restoring_is_zero_when_neutral_and_upright() {
        let mut p = test_params();
        p.r_g_m = Vector3::zeros();
        p.r_b_m = Vector3::zeros();
        p.displaced_volume_m3 = p.mass_kg / p.water_density_kgpm3;
        let m = VehicleModel::new(p).unwrap();
        let g = m.restoring(&EulerTrig::new(0.3, -0.2, 1.0));
        assert!(g.norm() < 1e-12);
    }
}
