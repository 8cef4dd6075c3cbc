//! Section 4 of the paper as ready-made values, for Rust users and firmware without Python.

use nalgebra::Matrix5;

use crate::augmented::b_bar1;
use crate::control::adaptive::{AdaptiveFtc, AdaptiveGains, AdaptiveState};
use crate::params::PantographParams;
#[cfg(feature = "alloc")]
use crate::sim::{ControllerSpec, Scenario};

/// P of the LMI design (22)-(23) of the paper plant at uncertainty scale 0.9, as
/// `pantors.paper.paper_design().P` computes it (tests/test_paper.py checks that it satisfies
/// LMIs (22)-(23)).
/// Units follow xbar = [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)].
#[rustfmt::skip]
pub const PAPER_P: [[f64; 5]; 5] = [
    [23.803038525109677, 127.17934183333507, -13.08122176964425, -2715.441690453918, -1183.5499646631763],
    [127.17934183333507, 713.9396835638673, -67.11346841282695, -14174.8818428986, -6095.25394310525],
    [-13.08122176964425, -67.11346841282695, 9.493792549513985, 1485.004539905891, 705.6996489932708],
    [-2715.441690453918, -14174.8818428986, 1485.004539905891, 324704.01723516226, 133336.17644958865],
    [-1183.5499646631763, -6095.25394310525, 705.6996489932708, 133336.17644958865, 65036.83162282022],
];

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

/// Section 4's scenario with the adaptive FTC ([`Scenario::paper`]: dt = 1e-5 s, 1 kHz).
#[cfg(feature = "alloc")]
pub fn paper_scenario() -> Scenario {
    Scenario::paper(ControllerSpec::AdaptiveFtc(paper_adaptive()))
}
