//! The pantograph on its catenary: eqs. (1)-(4) and the contact force (3).
//!
//! State x = [x1', x2', x1, x2]: head and frame velocities [m/s] and displacements [m].
//! The matrices are derived from eq. (2); the printed A (rows 3-4), B1 and a23/a24 (m3) are
//! typos (docs/paper.md).

use nalgebra::{Matrix1x4, Matrix4, SVector, SimdRealField, Vector4};

use crate::control::firmware::Readings;
use crate::fused::mul_add;
use crate::noise::AeroForces;
use crate::params::PantographParams;

/// The catenary at the contact point at one instant, eq. (1) (f64, or lanes of f64).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Catenary<T = f64> {
    /// kc(t) [N/m].
    pub stiffness: T,
    /// bc(t) [N s/m].
    pub damping: T,
}

/// The forces that drive the plant at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantInputs<T = f64> {
    /// What the (faulty) actuator delivers to the frame, rho u + f [N].
    pub actuator: T,
    /// The aerodynamic forces [N].
    pub aero: AeroForces<T>,
}

/// What eqs. (1)-(3) need of the parameters, in one scalar type: f64 for one run, or lanes
/// of f64 (one scenario per lane) for a pack. The one place the plant's equations live.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantCoefficients<T = f64> {
    /// The head mass's reciprocal 1/m1 [1/kg] (a multiply in the step, not a division).
    pub inv_m1: T,
    /// The frame mass's reciprocal 1/m2 [1/kg].
    pub inv_m2: T,
    /// Head suspension stiffness k1 [N/m].
    pub k1: T,
    /// Head suspension damping b1 [N s/m].
    pub b1: T,
    /// Frame damping b2 [N s/m].
    pub b2: T,
    /// Mean catenary stiffness kc0 [N/m].
    pub kc0: T,
    /// Catenary stiffness swing kc1 [N/m].
    pub kc1: T,
    /// Mean catenary damping bc0 [N s/m].
    pub bc0: T,
    /// Catenary damping swing bc1 [N s/m].
    pub bc1: T,
    /// delta_1..delta_8 of (4).
    pub deltas: [T; 8],
}

impl PlantCoefficients<f64> {
    /// The coefficients of parameters already made effective (nominal honoured).
    fn of(p: &PantographParams) -> Self {
        PlantCoefficients {
            inv_m1: 1.0 / p.m1,
            inv_m2: 1.0 / p.m2,
            k1: p.k1,
            b1: p.b1,
            b2: p.b2,
            kc0: p.kc0,
            kc1: p.kc1,
            bc0: p.bc0,
            bc1: p.bc1,
            deltas: p.deltas,
        }
    }
}

impl<T: SimdRealField + Copy> PlantCoefficients<T> {
    /// kc(t) and bc(t) from s = sin(omega_span t), eq. (1).
    #[inline(always)]
    pub fn catenary_from_sine(&self, s: T) -> Catenary<T> {
        Catenary {
            stiffness: mul_add(self.kc1, s, self.kc0),
            damping: mul_add(self.bc1, s, self.bc0),
        }
    }

    /// Unclipped contact force C x [N] (head-suspension force).
    #[inline(always)]
    pub fn contact_force_raw(&self, x: &Vector4<T>) -> T {
        mul_add(self.k1, x[3] - x[2], self.b1 * (x[1] - x[0]))
    }

    /// dx/dt of eq. (6) on the catenary `catenary` under `inputs`.
    #[inline(always)]
    pub fn derivative_on(
        &self,
        catenary: &Catenary<T>,
        x: &Vector4<T>,
        inputs: &PlantInputs<T>,
    ) -> Vector4<T> {
        let (kc, bc) = (catenary.stiffness, catenary.damping);
        let (w1, w2) = (inputs.aero.frame, inputs.aero.head);
        let (v1, v2, x1, x2) = (x[0], x[1], x[2], x[3]);
        let d = &self.deltas;
        // Suspension force on the head (the raw contact force) acts on both masses.
        let suspension = mul_add(self.k1, x2 - x1, self.b1 * (v2 - v1));
        // d_a v1 + d_b v2 + d_c x1 + d_d x2, left to right.
        let uncertain =
            |d: &[T]| mul_add(d[3], x2, mul_add(d[2], x1, mul_add(d[1], v2, d[0] * v1)));
        // The command reaches acc2 last, so the step's longest chain (the controller's output)
        // passes one add and one multiply-add.
        let head = mul_add(-kc, x1, -bc * v1) + suspension + w2;
        let frame = mul_add(-self.b2, v2, -suspension) + w1 + inputs.actuator;
        let acc1 = mul_add(head, self.inv_m1, uncertain(&d[..4]));
        let acc2 = mul_add(frame, self.inv_m2, uncertain(&d[4..]));
        Vector4::new(acc1, acc2, v1, v2)
    }

    /// d/dt of the augmented state xbar = [chi, x] (eq. 7): chi' = y_r - C x and eq. (6) for
    /// x, for the reference y_r [N].
    #[inline(always)]
    pub fn augmented_derivative_on(
        &self,
        catenary: &Catenary<T>,
        xbar: &SVector<T, 5>,
        reference: T,
        inputs: &PlantInputs<T>,
    ) -> SVector<T, 5> {
        let x = plant_part(xbar);
        let dx = self.derivative_on(catenary, &x, inputs);
        SVector::<T, 5>::new(
            reference - self.contact_force_raw(&x),
            dx[0],
            dx[1],
            dx[2],
            dx[3],
        )
    }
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
    coefficients: PlantCoefficients,
}

impl Plant {
    /// The plant of `params` (with `params.nominal` honoured).
    pub fn new(params: &PantographParams) -> Self {
        let params = params.effective();
        Plant {
            params,
            omega_span: params.span_frequency(),
            coefficients: PlantCoefficients::of(&params),
        }
    }

    /// The parameters in force (kc1, bc1, deltas zeroed for the nominal plant).
    pub fn params(&self) -> &PantographParams {
        &self.params
    }

    /// Their coefficients, the plant's equations ([`PlantCoefficients`]).
    pub fn coefficients(&self) -> &PlantCoefficients {
        &self.coefficients
    }

    /// Catenary stiffness kc(t) [N/m] and damping bc(t) [N s/m] at the contact point, eq. (1).
    #[inline]
    pub fn catenary(&self, t: f64) -> Catenary {
        self.catenary_from_sine(libm::sin(self.span_phase(t)))
    }

    /// The argument of the catenary's sine at time t [s]: omega_span t [rad].
    #[inline]
    pub fn span_phase(&self, t: f64) -> f64 {
        self.omega_span * t
    }

    /// [`Plant::catenary`] from sin(omega_span t), for callers that have the sine already.
    #[inline]
    pub fn catenary_from_sine(&self, s: f64) -> Catenary {
        self.coefficients.catenary_from_sine(s)
    }

    /// Unclipped contact force C x [N] (head-suspension force).
    #[inline]
    pub fn contact_force_raw(&self, x: &Vector4<f64>) -> f64 {
        self.coefficients.contact_force_raw(x)
    }

    /// What the firmware's sensors read at the augmented state xbar = [chi, x1', x2', x1, x2]:
    /// the true signals of [`SIGNALS`](crate::control::firmware::SIGNALS), exactly (a sampled
    /// run adds its sensors' noise and filters to these).
    #[inline]
    pub fn readings(&self, xbar: &SVector<f64, 5>) -> Readings<f64> {
        Readings::from_array(truth(&self.coefficients, xbar.as_slice()))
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
        self.coefficients.derivative_on(catenary, x, inputs)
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
        self.coefficients
            .augmented_derivative_on(catenary, xbar, reference, inputs)
    }
}

/// The true signals of [`SIGNALS`](crate::control::firmware::SIGNALS) from the plant's xbar.
#[inline(always)]
pub(crate) fn truth(plant: &PlantCoefficients<f64>, y: &[f64]) -> [f64; 5] {
    let x = plant_part(&SVector::<f64, 5>::from([y[0], y[1], y[2], y[3], y[4]]));
    [y[3], y[1], y[4], y[2], plant.contact_force_raw(&x)]
}

/// Views the plant part [x1', x2', x1, x2] of an augmented state [chi, x1', x2', x1, x2].
#[inline(always)]
pub fn plant_part<T: SimdRealField + Copy>(xbar: &SVector<T, 5>) -> Vector4<T> {
    Vector4::new(xbar[1], xbar[2], xbar[3], xbar[4])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 1 with b2 apart from b1, catenary amplitudes apart from the means and eight
    /// different deltas, so a swapped index or a dropped term shows.
    fn uneven() -> PantographParams {
        PantographParams {
            b2: 55.0,
            kc1: 3100.0,
            bc1: 95.0,
            deltas: [0.3, -1.1, 2.5, -0.7, 1.9, -2.3, 0.45, 1.3],
            ..PantographParams::default()
        }
    }

    /// States [x1', x2', x1, x2]: C x < 0, C x > 0 and C x > 0 for the default parameters.
    const STATES: [[f64; 4]; 3] = [
        [0.42, -0.17, 0.031, -0.012],
        [-0.25, 0.6, -0.018, 0.027],
        [1.3, 0.9, 0.055, 0.071],
    ];

    fn inputs() -> PlantInputs {
        PlantInputs {
            actuator: 137.5,
            aero: AeroForces {
                frame: -12.25,
                head: 8.5,
            },
        }
    }

    /// Checks `plant`'s derivative at t against (A + DeltaA1(t) + DeltaA2) x + B1 (actuator +
    /// frame) + B2 head, entry by entry, relative to the sum of the terms' magnitudes.
    fn assert_matrix_form(p: &PantographParams, t: f64, x: &Vector4<f64>, u: &PlantInputs) {
        let plant = Plant::new(p);
        let m = PlantMatrices::new(p);
        let (da1, da2) = (PlantMatrices::delta_a1(p, t), PlantMatrices::delta_a2(p));
        let push = u.actuator + u.aero.frame;
        let expected = (m.a + da1 + da2) * x + m.b1 * push + m.b2 * u.aero.head;
        let scale = (m.a.abs() + da1.abs() + da2.abs()) * x.abs()
            + m.b1.abs() * (u.actuator.abs() + u.aero.frame.abs())
            + m.b2.abs() * u.aero.head.abs();
        let got = plant.derivative_on(&plant.catenary(t), x, u);
        assert_eq!(plant.derivative(t, x, u), got);
        for i in 0..4 {
            assert!(
                (got[i] - expected[i]).abs() <= 1e-12 * scale[i],
                "t = {t}, x = {x:?}, entry {i}: {} vs {}",
                got[i],
                expected[i]
            );
        }
    }

    #[test]
    fn matrices_match_eq2_for_default_params() {
        // m1 = 12, b1 = 70, k1 = 4740, m2 = 13, b2 = 70, kc0 = 7000, bc0 = 240.
        let m = PlantMatrices::new(&PantographParams::default());
        #[rustfmt::skip]
        let a = Matrix4::new(
            -310.0 / 12.0, 70.0 / 12.0,   -11740.0 / 12.0, 4740.0 / 12.0,
            70.0 / 13.0,   -140.0 / 13.0, 4740.0 / 13.0,   -4740.0 / 13.0,
            1.0,           0.0,           0.0,             0.0,
            0.0,           1.0,           0.0,             0.0,
        );
        assert_eq!(m.a, a);
        assert_eq!(m.b1, Vector4::new(0.0, 1.0 / 13.0, 0.0, 0.0));
        assert_eq!(m.b2, Vector4::new(1.0 / 12.0, 0.0, 0.0, 0.0));
        assert_eq!(m.c, Matrix1x4::new(-70.0, 70.0, -4740.0, 4740.0));
    }

    #[test]
    fn deltas_fill_the_acceleration_rows() {
        let p = uneven();
        // t = 0: sin = 0, so Delta A1 holds only delta_1..delta_4.
        let da1 = PlantMatrices::delta_a1(&p, 0.0);
        let da2 = PlantMatrices::delta_a2(&p);
        for j in 0..4 {
            assert_eq!(da1[(0, j)], p.deltas[j]);
            assert_eq!(da2[(1, j)], p.deltas[4 + j]);
            for i in 1..4 {
                assert_eq!(da1[(i, j)], 0.0);
            }
            for i in [0, 2, 3] {
                assert_eq!(da2[(i, j)], 0.0);
            }
        }
        // A quarter period later sin = 1: the catenary part -bc1/m1, -kc1/m1 joins.
        let da1 = PlantMatrices::delta_a1(&p, 0.65 / 4.0);
        assert!((da1[(0, 0)] - (-95.0 / 12.0 + 0.3)).abs() < 1e-12);
        assert!((da1[(0, 2)] - (-3100.0 / 12.0 + 2.5)).abs() < 1e-12);
    }

    #[test]
    fn derivative_matches_matrix_form_of_eq4() {
        let p = uneven();
        for t in [0.0, 0.0813, 0.1625, 0.37, 1.234, 12.6] {
            for x in STATES {
                assert_matrix_form(&p, t, &Vector4::from(x), &inputs());
            }
        }
    }

    #[test]
    fn derivative_rows_3_and_4_are_the_velocities() {
        let plant = Plant::new(&uneven());
        for x in STATES.map(Vector4::from) {
            let dx = plant.derivative(0.3, &x, &inputs());
            assert_eq!((dx[2], dx[3]), (x[0], x[1]));
        }
    }

    #[test]
    fn nominal_plant_drops_kc1_bc1_and_deltas() {
        let p = PantographParams {
            nominal: true,
            ..uneven()
        };
        let plant = Plant::new(&p);
        let expected = PantographParams {
            kc1: 0.0,
            bc1: 0.0,
            deltas: [0.0; 8],
            ..p
        };
        assert_eq!(*plant.params(), expected);
        assert_eq!(PlantMatrices::delta_a2(&p), Matrix4::zeros());
        for t in [0.0, 0.1625, 0.4875, 3.3] {
            let catenary = plant.catenary(t);
            assert_eq!((catenary.stiffness, catenary.damping), (p.kc0, p.bc0));
            assert_eq!(PlantMatrices::delta_a1(&p, t), Matrix4::zeros());
            for x in STATES {
                assert_matrix_form(&p, t, &Vector4::from(x), &inputs());
            }
        }
    }

    #[test]
    fn catenary_swings_kc0_plus_minus_kc1_at_quarter_periods() {
        let p = uneven();
        let plant = Plant::new(&p);
        // 2 pi v / L with v = 100 m/s, L = 65 m: one period is 0.65 s.
        assert!((p.span_frequency() - 2.0 * core::f64::consts::PI / 0.65).abs() < 1e-12);
        for (quarter, s) in [(0, 0.0), (1, 1.0), (2, 0.0), (3, -1.0), (4, 0.0), (5, 1.0)] {
            let c = plant.catenary(quarter as f64 * 0.65 / 4.0);
            let (kc, bc) = (p.kc0 + s * p.kc1, p.bc0 + s * p.bc1);
            assert!((c.stiffness - kc).abs() < 1e-9, "quarter {quarter}: {c:?}");
            assert!((c.damping - bc).abs() < 1e-9, "quarter {quarter}: {c:?}");
        }
    }

    #[test]
    fn contact_force_is_cx_clipped_at_zero() {
        let p = PantographParams::default();
        let plant = Plant::new(&p);
        let c = PlantMatrices::new(&p).c;
        // Frame above and faster than the head: C x = 70 * 0.2 + 4740 * 0.02 = 108.8 N.
        let pressing = Vector4::new(0.1, 0.3, 0.01, 0.03);
        // The mirror image: the suspension pulls the head down, C x = -108.8 N.
        let lifting = Vector4::new(0.3, 0.1, 0.03, 0.01);
        assert!((plant.contact_force_raw(&pressing) - 108.8).abs() < 1e-12);
        assert!(((c * pressing)[0] - 108.8).abs() < 1e-12);
        assert_eq!(
            plant.contact_force(&pressing),
            plant.contact_force_raw(&pressing)
        );
        assert!((plant.contact_force_raw(&lifting) + 108.8).abs() < 1e-12);
        assert_eq!(plant.contact_force(&lifting), 0.0);
        assert_eq!(plant.contact_force(&Vector4::zeros()), 0.0);
    }

    #[test]
    fn augmented_derivative_is_reference_minus_cx_then_the_plant() {
        let p = uneven();
        let plant = Plant::new(&p);
        let c = PlantMatrices::new(&p).c;
        let u = inputs();
        for (t, reference) in [(0.0, 150.0), (0.77, 90.0), (4.2, 0.0)] {
            for s in STATES {
                let xbar = SVector::<f64, 5>::new(-3.5, s[0], s[1], s[2], s[3]);
                let x = plant_part(&xbar);
                assert_eq!(x, Vector4::from(s));
                let d = plant.augmented_derivative(t, &xbar, reference, &u);
                // The integral takes the unclipped C x, negative ones included.
                let cx = (c * x)[0];
                let scale = reference.abs() + (c.abs() * x.abs())[0];
                assert!((d[0] - (reference - cx)).abs() <= 1e-12 * scale, "{d:?}");
                let dx = plant.derivative(t, &x, &u);
                assert_eq!(plant_part(&d), dx);
            }
        }
        // The first state has C x < 0, so chi' exceeds the reference.
        let xbar = SVector::<f64, 5>::new(0.0, 0.42, -0.17, 0.031, -0.012);
        assert!(plant.augmented_derivative(0.0, &xbar, 100.0, &u)[0] > 100.0);
    }
}
