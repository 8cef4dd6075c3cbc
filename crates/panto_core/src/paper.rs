//! Section 4 of the paper as ready-made values, for Rust users and firmware without Python.

use nalgebra::Matrix5;

use crate::augmented::b_bar1;
use crate::control::adaptive::{AdaptiveFtc, AdaptiveGains, AdaptiveState};
use crate::params::PantographParams;
#[cfg(feature = "alloc")]
use crate::sim::{ControllerSpec, Scenario};

/// P of the default LMI design (22)-(23) of the paper plant: uncertainty scale 0.3 with
/// Q = I, R = 1e-4, solved once by `pantors.lmi.design_lmi` (cvxpy + Clarabel) and shipped as
/// data, so every machine runs the same design whatever its solver build or BLAS
/// (tests/core/test_paper.py checks that it satisfies LMIs (22)-(23) and matches a fresh solve).
/// `pantors study faults` chose it: of its ten designs it gives the smallest contact-force
/// spread after every fault (README). Until 0.2 the default was scale 0.9 with Bryson's weights.
/// Units follow xbar = [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)].
#[rustfmt::skip]
pub const PAPER_P: [[f64; 5]; 5] = [
    [0.45408927629941903, 1.854823336920558, -1.6541448358466448, 27.497567453257897, -52.269780390666554],
    [1.854823336920558, 8.287488174920185, -6.918581888499187, 116.88743317677216, -217.88308363347812],
    [-1.6541448358466448, -6.918581888499187, 6.595326788854108, -97.98391745587814, 198.6723769291804],
    [27.497567453257897, 116.88743317677216, -97.98391745587814, 2089.2508617023764, -3230.4404064207297],
    [-52.269780390666554, -217.88308363347812, 198.6723769291804, -3230.4404064207297, 6252.810154860266],
];

/// K1 of the same design (u = K1 xbar) [N per unit of each state]: the fixed LMI gain.
pub const PAPER_K1: [f64; 5] = [
    1272.3819887263737,
    5321.752026794998,
    -5073.114410139807,
    75369.79275188447,
    -152820.23737290455,
];

/// T of the same design: the cost-bound matrix of (23)-(24) (T > P).
#[rustfmt::skip]
pub const PAPER_T: [[f64; 5]; 5] = [
    [0.45409128081779077, 1.8548259100701243, -1.6541471312620306, 27.497606291575714, -52.26985295175803],
    [1.8548259100701243, 8.28763753223712, -6.918591447010455, 116.8875953141002, -217.88338597998188],
    [-1.6541471312620306, -6.918591447010455, 6.595474150315584, -97.98406191146186, 198.67264715493423],
    [27.497606291575714, 116.8875953141002, -97.98406191146186, 2089.2672259998467, -3230.4449945607885],
    [-52.26985295175803, -217.88338597998188, 198.67264715493423, -3230.4449945607885, 6252.832590516376],
];

/// gamma of the same design: the attenuation level of (24).
pub const PAPER_GAMMA: f64 = 0.0017877572608222068;
/// tau of the same design: the S-procedure multiplier of (22).
pub const PAPER_TAU: f64 = 45.21624930175724;
/// Uncertainty scale of the design: Lemma 2 covers this share of the paper's catenary swing
/// (kc1, bc1); the simulation runs on the full swing. The paper's full swing is infeasible.
pub const PAPER_UNCERTAINTY_SCALE: f64 = 0.3;
/// Diagonal of the state weight Q of (21) (Q = I: chi [N s], velocities [m/s] and
/// displacements [m] weighed alike).
pub const PAPER_Q_DIAG: [f64; 5] = [1.0; 5];
/// Input weight R of (21) [1/N^2].
pub const PAPER_R: f64 = 1e-4;

/// P of [`PAPER_P`] as a matrix.
pub fn paper_p() -> Matrix5<f64> {
    Matrix5::from_fn(|i, j| PAPER_P[i][j])
}

/// The adaptive FTC with Section 4's gains, initial estimates and [`PAPER_P`].
pub fn paper_adaptive() -> AdaptiveFtc<f64> {
    AdaptiveFtc::new(
        &paper_p(),
        &b_bar1(&PantographParams::default()),
        AdaptiveGains::paper(),
        AdaptiveState::paper(),
    )
    .expect("PAPER_P is symmetric positive definite")
}

/// Section 4's scenario with the adaptive FTC ([`Scenario::paper`]: dt = 5e-5 s, 1 kHz).
#[cfg(feature = "alloc")]
pub fn paper_scenario() -> Scenario {
    Scenario::paper(ControllerSpec::AdaptiveFtc(paper_adaptive()))
}
