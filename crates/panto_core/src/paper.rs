//! Section 4 of the paper as ready-made values, for Rust users and firmware without Python.

use nalgebra::Matrix5;

use crate::augmented::b_bar1;
use crate::control::adaptive::{AdaptiveFtc, AdaptiveGains, AdaptiveState};
use crate::params::PantographParams;
#[cfg(feature = "alloc")]
use crate::sim::{ControllerSpec, Scenario};

/// P of the default LMI design (22)-(23) of the paper plant: uncertainty scale 0.3 with
/// Q = I, R = 1e-4, as `pantors.paper.paper_design().P` computes it (tests/test_paper.py
/// checks that it satisfies LMIs (22)-(23)). `pantors study faults` chose it: of its eight
/// designs it gives the smallest contact-force spread after every fault (README). Until 0.2
/// the default was scale 0.9 with Bryson's weights.
/// Units follow xbar = [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)].
#[rustfmt::skip]
pub const PAPER_P: [[f64; 5]; 5] = [
    [0.45408927629941903, 1.854823336920558, -1.6541448358466448, 27.497567453257897, -52.269780390666554],
    [1.854823336920558, 8.287488174920185, -6.918581888499187, 116.88743317677216, -217.88308363347812],
    [-1.6541448358466448, -6.918581888499187, 6.595326788854108, -97.98391745587814, 198.6723769291804],
    [27.497567453257897, 116.88743317677216, -97.98391745587814, 2089.2508617023764, -3230.4404064207297],
    [-52.269780390666554, -217.88308363347812, 198.6723769291804, -3230.4404064207297, 6252.810154860266],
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

/// Section 4's scenario with the adaptive FTC ([`Scenario::paper`]: dt = 5e-5 s, 1 kHz).
#[cfg(feature = "alloc")]
pub fn paper_scenario() -> Scenario {
    Scenario::paper(ControllerSpec::AdaptiveFtc(paper_adaptive()))
}
