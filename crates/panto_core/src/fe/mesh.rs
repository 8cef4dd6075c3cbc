//! Nodes, degrees of freedom and element matrices of the catenary.
//!
//! Both wires share the nodes' x positions, so a node carries four degrees of freedom
//! ([`CONTACT_W`], [`CONTACT_TURN`], [`MESSENGER_W`], [`MESSENGER_TURN`]: heights [m] and
//! slopes [rad]) and the matrices, numbered node by node, are banded (a dropper joins two
//! degrees of freedom of one node). Nodes sit at every support and dropper, and elements
//! between them are equal and no longer than the element length asked for.

use alloc::vec::Vec;

use nalgebra_sparse::{CooMatrix, CscMatrix};

use super::{CatenarySpec, WireSpec};

/// Contact-wire height at a node.
pub const CONTACT_W: usize = 0;
/// Contact-wire slope at a node.
pub const CONTACT_TURN: usize = 1;
/// Messenger height at a node.
pub const MESSENGER_W: usize = 2;
/// Messenger slope at a node.
pub const MESSENGER_TURN: usize = 3;
/// Degrees of freedom per node.
pub const PER_NODE: usize = 4;

/// Which wire an element belongs to: the offset of its height within a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WireKind {
    /// The contact wire.
    Contact,
    /// The messenger.
    Messenger,
}

impl WireKind {
    /// Offset of the wire's height within a node's degrees of freedom.
    pub fn offset(self) -> usize {
        match self {
            WireKind::Contact => CONTACT_W,
            WireKind::Messenger => MESSENGER_W,
        }
    }

    /// The wire's data in `spec`.
    pub fn of(self, spec: &CatenarySpec) -> &WireSpec {
        match self {
            WireKind::Contact => &spec.contact_wire,
            WireKind::Messenger => &spec.messenger,
        }
    }
}

/// The nodes of a catenary.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Node positions [m], increasing.
    pub x: Vec<f64>,
    /// Node of each support (the first and last are the anchors).
    pub support_nodes: Vec<usize>,
    /// Node of each dropper, along the model.
    pub dropper_nodes: Vec<usize>,
}

impl Mesh {
    /// Nodes at the supports and droppers of `spec`, and between them equal elements no
    /// longer than its element length.
    pub fn new(spec: &CatenarySpec) -> Self {
        let mut marks: Vec<(f64, Option<usize>)> =
            spec.support_positions().map(|x| (x, None)).collect();
        marks.extend(spec.dropper_x().enumerate().map(|(i, x)| (x, Some(i))));
        marks.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut x = alloc::vec![marks[0].0];
        let mut support_nodes = alloc::vec![0];
        let mut dropper_nodes = alloc::vec![0; spec.dropper_positions.len() * spec.n_spans];
        for w in marks.windows(2) {
            let (a, b) = (w[0].0, w[1].0);
            let n = libm::ceil((b - a) / spec.element_length - 1e-9).max(1.0) as usize;
            for k in 1..=n {
                x.push(if k == n {
                    b
                } else {
                    a + (b - a) * k as f64 / n as f64
                });
            }
            match w[1].1 {
                Some(d) => dropper_nodes[d] = x.len() - 1,
                None => support_nodes.push(x.len() - 1),
            }
        }
        Mesh {
            x,
            support_nodes,
            dropper_nodes,
        }
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.x.len()
    }

    /// Element j spans nodes j and j + 1; its length [m].
    pub fn element_length(&self, j: usize) -> f64 {
        self.x[j + 1] - self.x[j]
    }

    /// The element holding x [m] (the last one at the far end) and where in it, xi in [0, 1].
    pub fn locate(&self, x: f64, hint: usize) -> (usize, f64) {
        let last = self.x.len() - 2;
        let mut j = hint.min(last);
        while j < last && x > self.x[j + 1] {
            j += 1;
        }
        while j > 0 && x < self.x[j] {
            j -= 1;
        }
        let xi = ((x - self.x[j]) / self.element_length(j)).clamp(0.0, 1.0);
        (j, xi)
    }

    /// The full indices of a wire's element j: [w_j, turn_j, w_j+1, turn_j+1].
    pub fn element_dofs(&self, kind: WireKind, j: usize) -> [usize; 4] {
        let o = kind.offset();
        [
            PER_NODE * j + o,
            PER_NODE * j + o + 1,
            PER_NODE * (j + 1) + o,
            PER_NODE * (j + 1) + o + 1,
        ]
    }
}

/// Hermite shape functions of a beam element of length h [m] at xi in [0, 1]: the height
/// there from [w_a, turn_a, w_b, turn_b].
pub fn shape(h: f64, xi: f64) -> [f64; 4] {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ]
}

/// Stiffness of a tensioned Euler-Bernoulli beam element: bending EI plus the string's
/// geometric stiffness T (consistent, from the Hermite shapes).
pub fn element_stiffness(w: &WireSpec, h: f64) -> [[f64; 4]; 4] {
    let b = w.bending_stiffness / (h * h * h);
    let t = w.tension / (30.0 * h);
    let h2 = h * h;
    let bend = [
        [12.0, 6.0 * h, -12.0, 6.0 * h],
        [6.0 * h, 4.0 * h2, -6.0 * h, 2.0 * h2],
        [-12.0, -6.0 * h, 12.0, -6.0 * h],
        [6.0 * h, 2.0 * h2, -6.0 * h, 4.0 * h2],
    ];
    let geo = [
        [36.0, 3.0 * h, -36.0, 3.0 * h],
        [3.0 * h, 4.0 * h2, -3.0 * h, -h2],
        [-36.0, -3.0 * h, 36.0, -3.0 * h],
        [3.0 * h, -h2, -3.0 * h, 4.0 * h2],
    ];
    core::array::from_fn(|r| core::array::from_fn(|c| b * bend[r][c] + t * geo[r][c]))
}

/// Consistent mass of a beam element.
pub fn element_mass(w: &WireSpec, h: f64) -> [[f64; 4]; 4] {
    let m = w.mass_per_length * h / 420.0;
    let h2 = h * h;
    let base = [
        [156.0, 22.0 * h, 54.0, -13.0 * h],
        [22.0 * h, 4.0 * h2, 13.0 * h, -3.0 * h2],
        [54.0, 13.0 * h, 156.0, -22.0 * h],
        [-13.0 * h, -3.0 * h2, -22.0 * h, 4.0 * h2],
    ];
    core::array::from_fn(|r| core::array::from_fn(|c| m * base[r][c]))
}

/// Consistent load of the element's own weight (downward) [N, N m].
pub fn element_weight(w: &WireSpec, h: f64, gravity: f64) -> [f64; 4] {
    let q = -w.mass_per_length * gravity * h;
    [q / 2.0, q * h / 12.0, q / 2.0, -q * h / 12.0]
}

/// Collects matrix entries on the degrees of freedom a numbering keeps.
pub struct Assembler<'a> {
    /// Reduced index of each full index (None: not an unknown).
    pub numbering: &'a [Option<usize>],
    coo: CooMatrix<f64>,
}

impl<'a> Assembler<'a> {
    /// An empty matrix of order `n` over `numbering`'s unknowns (its reduced indices < n).
    pub fn new(numbering: &'a [Option<usize>], n: usize) -> Self {
        Assembler {
            numbering,
            coo: CooMatrix::new(n, n),
        }
    }

    /// Adds v at (a, b) (full indices), kept even when 0 so that the pattern does not depend
    /// on the values.
    pub fn add(&mut self, a: usize, b: usize, v: f64) {
        if let (Some(r), Some(c)) = (self.numbering[a], self.numbering[b]) {
            self.coo.push(r, c, v);
        }
    }

    /// Adds a 4x4 element matrix on the full indices `dofs`.
    pub fn add_element(&mut self, dofs: &[usize; 4], m: &[[f64; 4]; 4], scale: f64) {
        for (r, &a) in dofs.iter().enumerate() {
            for (c, &b) in dofs.iter().enumerate() {
                self.add(a, b, scale * m[r][c]);
            }
        }
    }

    /// The matrix (duplicates summed).
    pub fn finish(self) -> CscMatrix<f64> {
        CscMatrix::from(&self.coo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_interpolate_a_cubic_exactly() {
        // w(x) = 1 + 2x - x^2 + 0.5 x^3 on [0.3, 1.1].
        let w = |x: f64| 1.0 + 2.0 * x - x * x + 0.5 * x * x * x;
        let dw = |x: f64| 2.0 - 2.0 * x + 1.5 * x * x;
        let (a, b) = (0.3, 1.1);
        let h = b - a;
        for xi in [0.0, 0.2, 0.5, 0.9, 1.0] {
            let n = shape(h, xi);
            let v = n[0] * w(a) + n[1] * dw(a) + n[2] * w(b) + n[3] * dw(b);
            assert!((v - w(a + xi * h)).abs() < 1e-14);
        }
    }

    #[test]
    fn element_matrices_are_symmetric_and_a_rigid_lift_costs_nothing() {
        let w = WireSpec {
            mass_per_length: 1.35,
            tension: 22_000.0,
            bending_stiffness: 179.05,
        };
        let k = element_stiffness(&w, 0.25);
        let m = element_mass(&w, 0.25);
        for r in 0..4 {
            for c in 0..4 {
                assert_eq!(k[r][c], k[c][r]);
                assert_eq!(m[r][c], m[c][r]);
            }
            // A rigid lift [1, 0, 1, 0] stores no energy.
            assert!((k[r][0] + k[r][2]).abs() < 1e-9);
        }
        // The mass matrix carries the element's mass under a rigid lift.
        let lift: f64 = [0, 2].iter().flat_map(|&r| [0, 2].map(|c| m[r][c])).sum();
        assert!((lift - 1.35 * 0.25).abs() < 1e-12);
    }
}
