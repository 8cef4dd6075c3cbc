//! The assembled catenary: stiffness (every dropper taut) and mass on one sparse pattern (the
//! statics'), the same two as bands (a run's), and the droppers' places in them.

use alloc::vec::Vec;

use nalgebra::DVector;
use nalgebra_sparse::CscMatrix;

use super::CatenarySpec;
use super::band::{HALF_BAND, SymBand};
use super::mesh::{
    Assembler, CONTACT_W, MESSENGER_W, Mesh, PER_NODE, WireKind, element_mass, element_stiffness,
    shape,
};
use crate::error::{CoreError, Rule};

/// One degree of freedom that reads the contact wire's height at a point: its reduced index
/// and the shape function's value there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tap {
    pub(crate) row: usize,
    pub(crate) shape: f64,
}

/// The height the taps read from `v` (a displacement, a velocity, ...).
pub(crate) fn read(taps: &[Tap], v: &DVector<f64>) -> f64 {
    taps.iter().map(|t| t.shape * v[t.row]).sum()
}

/// A dropper in the assembled system.
pub(crate) struct DropperEntries {
    /// Its stiffness when taut [N/m].
    pub(crate) stiffness: f64,
    /// Reduced index of its contact-wire height.
    pub(crate) contact: Option<usize>,
    /// Reduced index of its messenger height.
    pub(crate) messenger: Option<usize>,
}

impl DropperEntries {
    /// Its stretch (messenger minus contact wire) in `u` [m] (or its rate, ...).
    pub(crate) fn stretch(&self, u: &[f64]) -> f64 {
        self.messenger.map_or(0.0, |m| u[m]) - self.contact.map_or(0.0, |c| u[c])
    }
}

/// The assembled catenary.
pub(crate) struct System {
    /// Reduced index of each full degree of freedom (the anchors' heights are fixed).
    pub(crate) numbering: Vec<Option<usize>>,
    pub(crate) stiffness: CscMatrix<f64>,
    pub(crate) mass: CscMatrix<f64>,
    pub(crate) droppers: Vec<DropperEntries>,
}

/// A run's stiffness and mass, as bands.
pub(crate) struct Bands {
    pub(crate) stiffness: SymBand,
    pub(crate) mass: SymBand,
}

impl Bands {
    /// The bands of `sys`'s matrices. Numbered node by node they are banded (the mesh's
    /// doing); a wider one is refused by its half-bandwidth rather than run slowly.
    pub(crate) fn of(sys: &System) -> Result<Self, CoreError> {
        let band = |m: &CscMatrix<f64>| {
            SymBand::from_csc(m).map_err(|width| {
                CoreError::new(
                    "half_bandwidth",
                    width as f64,
                    Rule::AtMost {
                        limit: HALF_BAND as f64,
                    },
                )
            })
        };
        Ok(Bands {
            stiffness: band(&sys.stiffness)?,
            mass: band(&sys.mass)?,
        })
    }
}

/// Reduced indices: every degree of freedom but the anchors' heights.
fn numbering(mesh: &Mesh) -> (Vec<Option<usize>>, usize) {
    let last = mesh.n_nodes() - 1;
    let mut numbering = alloc::vec![None; PER_NODE * mesh.n_nodes()];
    let mut n = 0;
    for (i, slot) in numbering.iter_mut().enumerate() {
        let (node, d) = (i / PER_NODE, i % PER_NODE);
        let anchored = (node == 0 || node == last) && (d == CONTACT_W || d == MESSENGER_W);
        if !anchored {
            *slot = Some(n);
            n += 1;
        }
    }
    (numbering, n)
}

impl System {
    /// The catenary `spec` on `mesh`, each dropper of unstretched length `dropper_length` [m]
    /// and stiffness `dropper_stiffness` [N/m] (the static state's).
    pub(crate) fn new(
        spec: &CatenarySpec,
        mesh: &Mesh,
        dropper_length: &[f64],
        dropper_stiffness: &[f64],
    ) -> Self {
        let (numbering, n) = numbering(mesh);
        // Stiffness and mass take the same entries (zeros included), so they share a pattern.
        let mut k = Assembler::new(&numbering, n);
        let mut m = Assembler::new(&numbering, n);
        for kind in [WireKind::Contact, WireKind::Messenger] {
            let w = kind.of(spec);
            for j in 0..mesh.n_nodes() - 1 {
                let h = mesh.element_length(j);
                let dofs = mesh.element_dofs(kind, j);
                k.add_element(&dofs, &element_stiffness(w, h), 1.0);
                m.add_element(&dofs, &element_mass(w, h), 1.0);
            }
        }
        for &node in &mesh.support_nodes[1..mesh.support_nodes.len() - 1] {
            let c = PER_NODE * node + CONTACT_W;
            let ms = PER_NODE * node + MESSENGER_W;
            k.add(c, c, spec.steady_arm.stiffness);
            m.add(c, c, spec.steady_arm.mass);
            k.add(ms, ms, spec.messenger_support_stiffness);
            m.add(ms, ms, 0.0);
        }
        for (d, &node) in mesh.dropper_nodes.iter().enumerate() {
            let (c, ms) = (PER_NODE * node + CONTACT_W, PER_NODE * node + MESSENGER_W);
            let kd = dropper_stiffness[d];
            let half = 0.5 * spec.dropper.mass_per_length * dropper_length[d];
            for (a, b, v) in [(c, c, kd), (ms, ms, kd), (c, ms, -kd), (ms, c, -kd)] {
                k.add(a, b, v);
            }
            for (a, b, v) in [
                (c, c, half + spec.clamp_mass_contact),
                (ms, ms, half + spec.clamp_mass_messenger),
                (c, ms, 0.0),
                (ms, c, 0.0),
            ] {
                m.add(a, b, v);
            }
        }
        let stiffness = k.finish();
        let mass = m.finish();
        debug_assert_eq!(stiffness.col_offsets(), mass.col_offsets());
        let droppers = mesh
            .dropper_nodes
            .iter()
            .enumerate()
            .map(|(d, &node)| DropperEntries {
                stiffness: dropper_stiffness[d],
                contact: numbering[PER_NODE * node + CONTACT_W],
                messenger: numbering[PER_NODE * node + MESSENGER_W],
            })
            .collect();
        System {
            numbering,
            stiffness,
            mass,
            droppers,
        }
    }

    /// Order of the system.
    pub(crate) fn order(&self) -> usize {
        self.stiffness.nrows()
    }

    /// The load of an upward force [N] at x [m] on the contact wire, and the taps that read
    /// the wire's height there.
    pub(crate) fn point_load(&self, mesh: &Mesh, x: f64, force: f64) -> (DVector<f64>, Vec<Tap>) {
        let taps = self.taps(mesh, x, 0).0;
        let mut rhs = DVector::zeros(self.order());
        for t in &taps {
            rhs[t.row] += force * t.shape;
        }
        (rhs, taps)
    }

    /// The taps at x [m], and the element holding x (searched from element `hint`).
    pub(crate) fn taps(&self, mesh: &Mesh, x: f64, hint: usize) -> (Vec<Tap>, usize) {
        let (j, xi) = mesh.locate(x, hint);
        let n = shape(mesh.element_length(j), xi);
        let dofs = mesh.element_dofs(WireKind::Contact, j);
        let taps = dofs
            .iter()
            .zip(n)
            .filter_map(|(&d, v)| self.numbering[d].map(|row| Tap { row, shape: v }))
            .collect();
        (taps, j)
    }

    /// Reduced index of the contact wire's height at each support (None: an anchor).
    pub(crate) fn support_rows(&self, mesh: &Mesh) -> Vec<Option<usize>> {
        mesh.support_nodes
            .iter()
            .map(|&s| self.numbering[PER_NODE * s + CONTACT_W])
            .collect()
    }

    /// (u K u + v M v) / 2 in one pass over the shared pattern [J].
    pub(crate) fn energy(&self, u: &DVector<f64>, v: &DVector<f64>) -> f64 {
        let (offsets, rows) = (self.stiffness.col_offsets(), self.stiffness.row_indices());
        let (kv, mv) = (self.stiffness.values(), self.mass.values());
        let mut e = 0.0;
        for c in 0..self.order() {
            for i in offsets[c]..offsets[c + 1] {
                let r = rows[i];
                e += kv[i] * u[r] * u[c] + mv[i] * v[r] * v[c];
            }
        }
        0.5 * e
    }
}
