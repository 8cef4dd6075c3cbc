//! The floor `simulate` is held against (issue 24): the same adaptive paper loop (plant,
//! catenary, the paper fault's bias, the adaptive laws (31)-(35), classic RK4), written as a
//! user who wants speed would write it in plain Rust: flat f64 arrays, the catenary's and the
//! bias's sines and the adaptive laws' exp(-beta t) by recurrences over the half step
//! (resynchronised with libm every [`RESYNC`] steps, as the lane kernel does), reciprocal masses
//! (one division per stage: K2's). Noise off, ideal actuator, rho = 1 (the paper's fault ramps
//! only from 10 s on: [`PlainLoop::new`] refuses longer runs), no recording. It agrees with
//! `simulate` to rounding (checked where the bench starts).

use panto_core::Scenario;
use panto_core::plant::{Plant, PlantCoefficients};
use panto_core::sim::ControllerSpec;

/// Steps between the recurrences' restarts from libm.
pub const RESYNC: usize = 1024;

/// The adaptive paper loop as flat numbers.
pub struct PlainLoop {
    /// The plant's coefficients (reciprocal masses, stiffnesses, dampings, deltas).
    plant: PlantCoefficients,
    omega_span: f64,
    bias: (f64, f64),
    reference: f64,
    p_b1: [f64; 5],
    gamma: [f64; 5],
    gamma1: f64,
    gamma2: f64,
    eta: f64,
    rho0: f64,
    epsilon: f64,
    beta: f64,
    dt: f64,
    steps: usize,
    y0: [f64; 12],
}

/// The time-only terms at one stage time: the catenary's sine, the bias, e_t.
#[derive(Clone, Copy)]
struct Terms {
    sine: f64,
    bias: f64,
    e_t: f64,
}

impl PlainLoop {
    /// From an adaptive scenario with the paper's fault, noise off and no actuator, of at most
    /// 10 s.
    pub fn new(sc: &Scenario) -> Self {
        let ControllerSpec::AdaptiveFtc(c) = &sc.controller else {
            panic!("the plain loop is the adaptive one");
        };
        assert!(sc.t_end <= 10.0 && sc.actuator.is_none() && sc.noise.power == 0.0);
        let sin = &sc.fault.bias.sinusoids;
        assert!(sin.len() == 1 && sin[0].phase == 0.0 && sc.fault.bias.constant == 0.0);
        let g = c.gains();
        let p = &sc.params;
        let st = c.initial();
        let mut y0 = [0.0; 12];
        y0[..5].copy_from_slice(&sc.x0);
        y0[5..10].copy_from_slice(st.k1_hat.as_slice());
        y0[10] = st.k4_hat;
        y0[11] = st.k5_hat;
        PlainLoop {
            plant: *Plant::new(p).coefficients(),
            omega_span: 2.0 * core::f64::consts::PI * p.speed / p.span_length,
            bias: (sin[0].amplitude, sin[0].omega),
            reference: sc.reference,
            p_b1: core::array::from_fn(|i| c.p_b1()[i]),
            gamma: core::array::from_fn(|i| g.gamma[(i, i)]),
            gamma1: g.gamma1,
            gamma2: g.gamma2,
            eta: g.eta,
            rho0: g.rho0,
            epsilon: g.epsilon,
            beta: g.beta,
            dt: sc.dt,
            steps: sc.n_steps(),
            y0,
        }
    }

    #[inline(always)]
    fn rate<const DIVIDE: bool>(&self, y: &[f64; 12], w: Terms) -> [f64; 12] {
        let [chi, v1, v2, x1, x2, ..] = *y;
        let (k4, k5) = (y[10], y[11]);
        let xbar = [chi, v1, v2, x1, x2];
        let mut s = 0.0;
        let mut k1x = 0.0;
        for i in 0..5 {
            s += self.p_b1[i] * xbar[i];
            k1x += y[5 + i] * xbar[i];
        }
        let abs_s = s.abs();
        let u = k1x - s * k4 * k4 / (abs_s * k4 + w.e_t) - 0.5 * self.eta * k5 * s;
        let kc = self.plant.kc0 + self.plant.kc1 * w.sine;
        let bc = self.plant.bc0 + self.plant.bc1 * w.sine;
        let suspension = self.plant.k1 * (x2 - x1) + self.plant.b1 * (v2 - v1);
        let d = &self.plant.deltas;
        let (f1, f2) = (
            -kc * x1 - bc * v1 + suspension,
            -self.plant.b2 * v2 - suspension + u + w.bias,
        );
        // simulate divided by the masses until 2026-12-24; the floor multiplies by 1/m.
        let (a1, a2) = if DIVIDE {
            (
                f1 / (1.0 / self.plant.inv_m1),
                f2 / (1.0 / self.plant.inv_m2),
            )
        } else {
            (f1 * self.plant.inv_m1, f2 * self.plant.inv_m2)
        };
        let acc1 = a1 + (d[0] * v1 + d[1] * v2 + d[2] * x1 + d[3] * x2);
        let acc2 = a2 + (d[4] * v1 + d[5] * v2 + d[6] * x1 + d[7] * x2);
        let mut r = [0.0; 12];
        r[0] = self.reference - suspension;
        r[1] = acc1;
        r[2] = acc2;
        r[3] = v1;
        r[4] = v2;
        for i in 0..5 {
            r[5 + i] = -self.gamma[i] * xbar[i] * s - self.rho0 * y[5 + i];
        }
        r[10] = self.gamma1 * abs_s - 0.5 * self.gamma1 * w.e_t * k4;
        r[11] = -0.5 * self.gamma2 * w.e_t * k5 + 0.5 * self.gamma2 * self.eta * s * s;
        r
    }

    /// The terms at t [s] by libm, as `simulate`'s clock evaluated them at each stage time
    /// until 2026-12-24 (it now shares the lanes' recurrences).
    #[inline(always)]
    fn libm_terms(&self, t: f64) -> Terms {
        Terms {
            sine: libm::sin(self.omega_span * t),
            bias: self.bias.0 * libm::sin(self.bias.1 * t),
            e_t: self.epsilon * libm::exp(-self.beta * t),
        }
    }

    /// [`PlainLoop::run`] with the time-only terms by libm at each new stage time (two a
    /// step, three calls each), as `simulate` had them (what the recurrences save), and with
    /// `DIVIDE` the masses' divisions too (what the reciprocals save).
    pub fn run_libm<const DIVIDE: bool>(&self) -> [f64; 12] {
        let h = self.dt;
        let mut y = self.y0;
        let mut now = self.libm_terms(0.0);
        for k in 0..self.steps {
            let t = k as f64 * h;
            let mid = self.libm_terms(t + 0.5 * h);
            let end = self.libm_terms(t + h);
            y = self.rk4::<DIVIDE>(&y, [now, mid, end]);
            now = end;
        }
        y
    }

    #[inline(always)]
    fn rk4<const DIVIDE: bool>(&self, y: &[f64; 12], [now, mid, end]: [Terms; 3]) -> [f64; 12] {
        let h = self.dt;
        let half = 0.5 * h;
        let k1 = self.rate::<DIVIDE>(y, now);
        let y2: [f64; 12] = core::array::from_fn(|i| y[i] + half * k1[i]);
        let k2 = self.rate::<DIVIDE>(&y2, mid);
        let y3: [f64; 12] = core::array::from_fn(|i| y[i] + half * k2[i]);
        let k3 = self.rate::<DIVIDE>(&y3, mid);
        let y4: [f64; 12] = core::array::from_fn(|i| y[i] + h * k3[i]);
        let k4 = self.rate::<DIVIDE>(&y4, end);
        core::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// Runs every step and returns the final joined state [xbar, K1hat, k4hat, k5hat].
    pub fn run(&self) -> [f64; 12] {
        let h = self.dt;
        let half = 0.5 * h;
        let (a, wb) = self.bias;
        // Rotations by the half step, and e_t's factor over it.
        let (ss, cs) = (
            libm::sin(self.omega_span * half),
            libm::cos(self.omega_span * half),
        );
        let (sb, cb) = (libm::sin(wb * half), libm::cos(wb * half));
        let decay = libm::exp(-self.beta * half);
        let mut y = self.y0;
        let (mut s_sin, mut s_cos, mut b_sin, mut b_cos, mut e_t) = (0.0, 1.0, 0.0, 1.0, 0.0);
        let mut now = Terms {
            sine: 0.0,
            bias: 0.0,
            e_t: 0.0,
        };
        for k in 0..self.steps {
            if k % RESYNC == 0 {
                let t = k as f64 * h;
                (s_sin, s_cos) = (
                    libm::sin(self.omega_span * t),
                    libm::cos(self.omega_span * t),
                );
                (b_sin, b_cos) = (libm::sin(wb * t), libm::cos(wb * t));
                e_t = self.epsilon * libm::exp(-self.beta * t);
                now = Terms {
                    sine: s_sin,
                    bias: a * b_sin,
                    e_t,
                };
            }
            let mut next = || {
                (s_sin, s_cos) = (s_sin * cs + s_cos * ss, s_cos * cs - s_sin * ss);
                (b_sin, b_cos) = (b_sin * cb + b_cos * sb, b_cos * cb - b_sin * sb);
                e_t *= decay;
                Terms {
                    sine: s_sin,
                    bias: a * b_sin,
                    e_t,
                }
            };
            let mid = next();
            let end = next();
            y = self.rk4::<false>(&y, [now, mid, end]);
            now = end;
        }
        y
    }
}
