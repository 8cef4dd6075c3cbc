//! The pantograph on its catenary: eqs. (1)-(4) and the contact force (3).
//!
//! State x = [x1', x2', x1, x2]: head and frame velocities [m/s] and displacements [m].
//! The matrices are derived from eq. (2); the printed A (rows 3-4), B1 and a23/a24 (m3) are
//! typos (docs/paper.md).

use nalgebra::{Matrix1x4, Matrix4, SVector, Vector4};

use crate::noise::AeroForces;
use crate::params::PantographParams;

/// The catenary at the contact point at one instant, eq. (1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Catenary {
    /// kc(t) [N/m].
    pub stiffness: f64,
    /// bc(t) [N s/m].
    pub damping: f64,
}

/// The forces that drive the plant at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantInputs {
    /// What the (faulty) actuator delivers to the frame, rho u + f [N].
    pub actuator: f64,
    /// The aerodynamic forces [N].
    pub aero: AeroForces,
}

/// The nominal linear model (4): xdot = A x + B1 (u + w1) + B2 w2, y = C x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantMatrices {
    /// System matrix with the mean catenary kc0, bc0.
    pub a: Matrix4<f64>,
    /// Input vector of the uplift and frame aerodynamic force: [0, 1/m2, 0, 0].
    pub b1: Vector4<f64>,
    /// Input vector of the head aerodynamic force: [1/m1, 0, 0, 0].
    pub b2: Vector4<f64>,
    /// Output row of the (unclipped) contact force: [-b1, b1, -k1, k1].
    pub c: Matrix1x4<f64>,
}

impl PlantMatrices {
    /// A, B1, B2, C of eq. (4), derived from eq. (2).
    pub fn new(p: &PantographParams) -> Self {
        let (m1, m2) = (p.m1, p.m2);
        #[rustfmt::skip]
        let a = Matrix4::new(
            -(p.b1 + p.bc0) / m1, p.b1 / m1,           -(p.k1 + p.kc0) / m1, p.k1 / m1,
            p.b1 / m2,            -(p.b1 + p.b2) / m2, p.k1 / m2,            -p.k1 / m2,
            1.0,                  0.0,                 0.0,                  0.0,
            0.0,                  1.0,                 0.0,                  0.0,
        );
        PlantMatrices {
            a,
            b1: Vector4::new(0.0, 1.0 / m2, 0.0, 0.0),
            b2: Vector4::new(1.0 / m1, 0.0, 0.0, 0.0),
            c: Matrix1x4::new(-p.b1, p.b1, -p.k1, p.k1),
        }
    }

    /// Delta A1(t) of eq. (4): the periodic catenary part and delta_1..delta_4 (x1'' row).
    pub fn delta_a1(p: &PantographParams, t: f64) -> Matrix4<f64> {
        let p = p.effective();
        let s = libm::sin(p.span_frequency() * t);
        let mut m = Matrix4::zeros();
        m[(0, 0)] = -p.bc1 / p.m1 * s + p.deltas[0];
        m[(0, 1)] = p.deltas[1];
        m[(0, 2)] = -p.kc1 / p.m1 * s + p.deltas[2];
        m[(0, 3)] = p.deltas[3];
        m
    }

    /// Delta A2 of eq. (4): delta_5..delta_8 (x2'' row).
    pub fn delta_a2(p: &PantographParams) -> Matrix4<f64> {
        let p = p.effective();
        let mut m = Matrix4::zeros();
        for j in 0..4 {
            m[(1, j)] = p.deltas[4 + j];
        }
        m
    }
}

/// The simulated (true) plant, eq. (2) with the uncertainties of (4), arranged for speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    params: PantographParams,
    omega_span: f64,
}

impl Plant {
    /// The plant of `params` (with `params.nominal` honoured).
    pub fn new(params: &PantographParams) -> Self {
        let params = params.effective();
        Plant {
            params,
            omega_span: params.span_frequency(),
        }
    }

    /// The parameters in force (kc1, bc1, deltas zeroed for the nominal plant).
    pub fn params(&self) -> &PantographParams {
        &self.params
    }

    /// Catenary stiffness kc(t) [N/m] and damping bc(t) [N s/m] at the contact point, eq. (1).
    #[inline]
    pub fn catenary(&self, t: f64) -> Catenary {
        let p = &self.params;
        let s = libm::sin(self.omega_span * t);
        Catenary {
            stiffness: p.kc0 + p.kc1 * s,
            damping: p.bc0 + p.bc1 * s,
        }
    }

    /// Unclipped contact force C x [N] (head-suspension force).
    #[inline]
    pub fn contact_force_raw(&self, x: &Vector4<f64>) -> f64 {
        let p = &self.params;
        p.k1 * (x[3] - x[2]) + p.b1 * (x[1] - x[0])
    }

    /// Contact force (3): max(C x, 0) [N].
    #[inline]
    pub fn contact_force(&self, x: &Vector4<f64>) -> f64 {
        self.contact_force_raw(x).max(0.0)
    }

    /// dx/dt of eq. (6) at time t [s] under the actuator and aerodynamic forces `inputs`.
    #[inline]
    pub fn derivative(&self, t: f64, x: &Vector4<f64>, inputs: &PlantInputs) -> Vector4<f64> {
        self.derivative_on(&self.catenary(t), x, inputs)
    }

    /// [`Plant::derivative`] for a catenary already evaluated at the time in question (the
    /// simulation shares it between RK4 stages at the same time).
    #[inline]
    pub fn derivative_on(
        &self,
        catenary: &Catenary,
        x: &Vector4<f64>,
        inputs: &PlantInputs,
    ) -> Vector4<f64> {
        let p = &self.params;
        let (kc, bc) = (catenary.stiffness, catenary.damping);
        let (w1, w2) = (inputs.aero.frame, inputs.aero.head);
        let (v1, v2, x1, x2) = (x[0], x[1], x[2], x[3]);
        let d = &p.deltas;
        // Suspension force on the head (the raw contact force) acts on both masses.
        let suspension = p.k1 * (x2 - x1) + p.b1 * (v2 - v1);
        let acc1 = (-bc * v1 - kc * x1 + suspension + w2) / p.m1
            + (d[0] * v1 + d[1] * v2 + d[2] * x1 + d[3] * x2);
        let acc2 = (-p.b2 * v2 - suspension + inputs.actuator + w1) / p.m2
            + (d[4] * v1 + d[5] * v2 + d[6] * x1 + d[7] * x2);
        Vector4::new(acc1, acc2, v1, v2)
    }

    /// d/dt of the augmented state xbar = [chi, x] (eq. 7): chi' = y_r - C x and eq. (6) for x,
    /// for the reference y_r [N] under `inputs`.
    #[inline]
    pub fn augmented_derivative(
        &self,
        t: f64,
        xbar: &SVector<f64, 5>,
        reference: f64,
        inputs: &PlantInputs,
    ) -> SVector<f64, 5> {
        self.augmented_derivative_on(&self.catenary(t), xbar, reference, inputs)
    }

    /// [`Plant::augmented_derivative`] for a catenary already evaluated.
    #[inline]
    pub fn augmented_derivative_on(
        &self,
        catenary: &Catenary,
        xbar: &SVector<f64, 5>,
        reference: f64,
        inputs: &PlantInputs,
    ) -> SVector<f64, 5> {
        let x = plant_part(xbar);
        let dx = self.derivative_on(catenary, &x, inputs);
        SVector::<f64, 5>::new(
            reference - self.contact_force_raw(&x),
            dx[0],
            dx[1],
            dx[2],
            dx[3],
        )
    }
}

/// Views the plant part [x1', x2', x1, x2] of an augmented state [chi, x1', x2', x1, x2].
#[inline]
pub fn plant_part(xbar: &SVector<f64, 5>) -> Vector4<f64> {
    Vector4::new(xbar[1], xbar[2], xbar[3], xbar[4])
}
