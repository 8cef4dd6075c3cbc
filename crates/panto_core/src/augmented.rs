//! The augmented system (7): xbar = [chi, x], chi = integral of (y_r - C x).

use nalgebra::{Matrix5, SMatrix, SVector, Vector5};

use crate::params::PantographParams;
use crate::plant::PlantMatrices;

/// Abar, Bbar1 and Bbar2 of eq. (7) with S = 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AugmentedMatrices {
    /// [[0, -C], [0, A]].
    pub a_bar: Matrix5<f64>,
    /// [0; B1].
    pub b_bar1: Vector5<f64>,
    /// [[1, 0], [0, B2]]: inputs omega_bar2 = [y_r, w2].
    pub b_bar2: SMatrix<f64, 5, 2>,
}

impl AugmentedMatrices {
    /// The augmented matrices of the nominal plant.
    pub fn new(p: &PantographParams) -> Self {
        let m = PlantMatrices::new(p);
        let mut a_bar = Matrix5::zeros();
        for j in 0..4 {
            a_bar[(0, 1 + j)] = -m.c[j];
            for i in 0..4 {
                a_bar[(1 + i, 1 + j)] = m.a[(i, j)];
            }
        }
        let mut b_bar1 = Vector5::zeros();
        let mut b_bar2 = SMatrix::<f64, 5, 2>::zeros();
        b_bar2[(0, 0)] = 1.0;
        for i in 0..4 {
            b_bar1[1 + i] = m.b1[i];
            b_bar2[(1 + i, 1)] = m.b2[i];
        }
        AugmentedMatrices {
            a_bar,
            b_bar1,
            b_bar2,
        }
    }
}

/// Bbar1 = [0, 0, 1/m2, 0, 0]: where the actuator enters the augmented state.
pub fn b_bar1(p: &PantographParams) -> SVector<f64, 5> {
    Vector5::new(0.0, 0.0, 1.0 / p.m2, 0.0, 0.0)
}
