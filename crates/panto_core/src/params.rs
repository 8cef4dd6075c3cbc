//! Pantograph and catenary parameters, Table 1 of the paper.

use crate::error::{CoreError, Rule, all_finite, non_negative, positive};
use crate::plausible::{Implausible, Slip};

crate::schema! {
    /// Two-mass pantograph on a catenary with periodic stiffness and damping, eqs. (1)-(4).
    /// SI units. The default is Table 1 of the paper with Section 4's values: kc1 = kc0,
    /// bc1 = bc0, all deltas 1, 360 km/h, L = 65 m.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PantographParams {
        /// head mass m1 [kg].
        m1: f64 = 12.0,
        /// head suspension damping b1 [N s/m].
        b1: f64 = 70.0,
        /// head suspension stiffness k1 [N/m].
        k1: f64 = 4740.0,
        /// frame mass m2 [kg].
        m2: f64 = 13.0,
        /// frame-to-vehicle damping b2 [N s/m].
        b2: f64 = 70.0,
        /// mean catenary stiffness kc0 [N/m].
        kc0: f64 = 7000.0,
        /// amplitude of the catenary stiffness variation over a span kc1 [N/m].
        kc1: f64 = 7000.0,
        /// mean catenary damping bc0 [N s/m].
        bc0: f64 = 240.0,
        /// amplitude of the catenary damping variation over a span bc1 [N s/m].
        bc1: f64 = 240.0,
        /// delta_1..delta_8 of Delta A1 (row of x1'') and Delta A2 (row of x2''),
        /// [1/s for delta_1,2,5,6; 1/s^2 for delta_3,4,7,8].
        deltas: [f64; 8] = [1.0; 8],
        /// train speed v [m/s] (100 m/s = 360 km/h).
        speed: f64 = 100.0,
        /// span length L [m]; the paper gives none, 65 m is a usual span.
        span_length: f64 = 65.0,
        /// if true the plant drops Delta A1(t) and Delta A2 (constant catenary kc0, bc0, no
        /// deltas): the nominal plant (4) the LMI is designed on.
        nominal: bool = false,
    }
}

impl PantographParams {
    /// Refuses non-finite values, masses or span <= 0, stiffness, damping or speed < 0, and a
    /// span frequency v / L that overflows. Errors name the params' own fields (`m1`); a
    /// scenario locates them in `params`.
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("m1", self.m1)?;
        positive("m2", self.m2)?;
        positive("span_length", self.span_length)?;
        for (name, v) in [
            ("b1", self.b1),
            ("k1", self.k1),
            ("b2", self.b2),
            ("kc0", self.kc0),
            ("kc1", self.kc1),
            ("bc0", self.bc0),
            ("bc1", self.bc1),
            ("speed", self.speed),
        ] {
            non_negative(name, v)?;
        }
        all_finite("deltas", &self.deltas)?;
        // speed / span_length overflows for a huge speed over a tiny span: sin(inf t) is NaN.
        let ratio = self.speed / self.span_length;
        if !ratio.is_finite() {
            return Err(CoreError::new("speed / span_length", ratio, Rule::Finite));
        }
        Ok(())
    }

    /// The values a pantograph can have but hardly does (a slip of unit, mostly); see
    /// [`crate::plausible`]. Validate first. Findings name the params' own fields (`speed`);
    /// the caller locates them (`params.speed`).
    pub fn implausible(&self) -> impl Iterator<Item = Implausible> {
        use crate::plausible::{USUAL_CATENARY_STIFFNESS, USUAL_MASS, USUAL_SPEED, outside};
        let stiffness_range = (0.0, self.kc0);
        let damping_range = (0.0, self.bc0);
        [
            outside("speed", self.speed, USUAL_SPEED, Slip::SpeedInKmh),
            outside(
                "kc0",
                self.kc0,
                USUAL_CATENARY_STIFFNESS,
                Slip::StiffnessInKiloNewton,
            ),
            outside("m1", self.m1, USUAL_MASS, Slip::MassInGrams),
            outside("m2", self.m2, USUAL_MASS, Slip::MassInGrams),
            outside("kc1", self.kc1, stiffness_range, Slip::NegativeCatenary),
            outside("bc1", self.bc1, damping_range, Slip::NegativeCatenary),
        ]
        .into_iter()
        .flatten()
    }

    /// Angular frequency of the catenary's variation 2 pi v / L [rad/s].
    pub fn span_frequency(&self) -> f64 {
        2.0 * core::f64::consts::PI * self.speed / self.span_length
    }

    /// The parameters the plant actually uses: with `nominal`, kc1 = bc1 = 0 and no deltas.
    pub fn effective(&self) -> PantographParams {
        if self.nominal {
            PantographParams {
                kc1: 0.0,
                bc1: 0.0,
                deltas: [0.0; 8],
                ..*self
            }
        } else {
            *self
        }
    }
}
