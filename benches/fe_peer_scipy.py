"""A plain numpy/scipy peer of pantors' finite-element catenary (issue 20, "FE speed"): the FE
a user would write instead, of the same model, run on the same inputs and checked against it.

The model is ``panto_core::fe`` re-written from its source, nothing more and nothing less:

- mesh: nodes at every support and dropper, equal elements between them no longer than
  ``element_length``; four degrees of freedom a node (contact-wire height and slope, messenger
  height and slope), numbered node by node; the anchors' heights (first and last node) fixed;
- messenger and contact wire as tensioned Euler-Bernoulli beams: Hermite elements, bending
  stiffness EI / h^3 and the string's consistent geometric stiffness T / (30 h), consistent
  mass; droppers as springs between the two heights of a node (EA / L0, or a fixed stiffness),
  half their mass and a clamp lumped on each wire; at each inner support a steady arm (mass and
  stiffness on the contact wire) and the messenger support's stiffness;
- statics: each wire hung under its weight with the contact wire held at its supports (height
  0) and at the droppers (the pre-sag parabola), the forces it needs there being the dropper
  tensions, the messenger hung from its supports under them; the unstretched dropper lengths
  from the gap less the stretch, four passes of the fixed point (the droppers' weight depends
  on their length);
- dynamics in displacements from the static state: Rayleigh damping C = alpha M + beta K
  (alpha and beta fitted to a ratio at two frequencies), Newmark's average acceleration in
  displacement form, the effective matrix K + a1 C + a0 M factored once and again only when
  a dropper goes slack or taut (a slack dropper leaves the matrix, its beta K damping leaves
  the history term, and its static tension is given back as a constant force); the factor is
  ``--solver banded`` (default: the matrix is banded, half-bandwidth 5, so LAPACK's banded
  Cholesky through ``scipy.linalg.cholesky_banded`` / ``cho_solve_banded``) or ``--solver
  splu`` (SuperLU, natural order, no pivoting); pantors uses a sparse Cholesky
  (nalgebra-sparse), so the three differ only in rounding;
- the pantograph: a chain of lumped masses (``two_mass``, ``three_mass``: head on the wire,
  spring and damper i from mass i to mass i + 1, the last to the ground, the static force on
  the last mass), at rest on the deflected wire at t = 0, advanced by the same Newmark step; or
  a constant moving force (``force``);
- the contact: a penalty spring between the head and the wire at the point the element's shape
  functions interpolate, its rank-one term solved by Sherman-Morrison with A^-1 at the
  element's four degrees of freedom cached while the element and the factor stay (one solve a
  step otherwise); the head lifts off when the force would turn negative and lands when it
  reaches the wire; each step is solved again while the contact or a dropper changes state, at
  most 12 times.

Left out: the active ("paper") pantograph and its firmware (controller, fault, noise, actuator,
sampling), the energy and work records, the stop flag, and the input checks (the core's; here
the inputs are pantors' own bundled data sets, already checked when they are loaded). The
record holds time, position, contact force, head, wire at contact, support uplift and the slack
count, as ``pantors.fe.RunResult``, so ``pantors.fe.en50318.statistics`` reads both alike.

    PYTHONPATH=python python benches/fe_peer_scipy.py --check   # 4 spans against pantors
    PYTHONPATH=python python benches/fe_peer_scipy.py --time    # 10 spans at 300 km/h, timed
    PYTHONPATH=python python benches/fe_peer_scipy.py --write   # both peers, BENCHMARKS.md

Agreement, measured: the statics to about 1e-13, the passage's records to a few 1e-10 (max |d|
over max |ref|) and the EN 50318 statistics to about 1e-10 each (a few 1e-9 for the smallest,
the minimum force); that is the scheme's rounding floor, not a modelling gap: the peer with
its two solvers (banded Cholesky, SuperLU) differs from itself by as much. The slack-dropper
count and the loss of contact agree record by record, and so does the number of slack-set
changes (the peer refactors at each; pantors corrects its one factor by low rank). Also
checked, not by ``--check``: three_mass, the moving force, set_60m (fixed dropper stiffness),
alpha/beta damping, a steady arm with stiffness, start and record_every, each to a few 1e-10.

``--check`` prints the largest relative difference of the contact-force history (max |dF| over
max |F|) and of each EN 50318 statistic; ``--time`` runs one EN 50318 passage of ``simple_55m``
(10 spans, 0.25 m elements, dt = 2e-4 s, from the first support to half a span before the last,
as ``pantors.fe.en50318.validate`` runs it) with pantors and with the peer, once each, and
prints the wall times, their ratio, the passage's real time, the agreement and the CPU (with
the load average: the machine may be shared, so a single run's times are rough).
"""

from __future__ import annotations

import argparse
import math
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from compare_peers import cpu_model, machine, write_section  # the benches' one set
from numpy.typing import NDArray
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.sparse.linalg import splu

from pantors import fe
from pantors.fe import en50318
from pantors.fe.solve import RunResult

Array = NDArray[np.float64]
Index = NDArray[np.intp]

PER_NODE = 4
CONTACT_W, MESSENGER_W = 0, 2
#: Newmark's average acceleration.
BETA, GAMMA = 0.25, 0.5
#: Passes of the dropper-length fixed point; most active-set passes a step.
LENGTH_PASSES, MAX_PASSES = 4, 12


# ------------------------------------------------------------------------------------------
# Elements and mesh
# ------------------------------------------------------------------------------------------


def element_stiffness(w: dict[str, float], h: Array) -> Array:
    """(E, 4, 4) stiffness of tensioned beam elements of lengths h: bending plus geometric."""
    b = w["bending_stiffness"] / h**3
    t = w["tension"] / (30.0 * h)
    one, h2 = np.ones_like(h), h * h
    bend = np.array([[12 * one, 6 * h, -12 * one, 6 * h],
                     [6 * h, 4 * h2, -6 * h, 2 * h2],
                     [-12 * one, -6 * h, 12 * one, -6 * h],
                     [6 * h, 2 * h2, -6 * h, 4 * h2]])
    geo = np.array([[36 * one, 3 * h, -36 * one, 3 * h],
                    [3 * h, 4 * h2, -3 * h, -h2],
                    [-36 * one, -3 * h, 36 * one, -3 * h],
                    [3 * h, -h2, -3 * h, 4 * h2]])
    return np.moveaxis(b * bend + t * geo, 2, 0)


def element_mass(w: dict[str, float], h: Array) -> Array:
    """(E, 4, 4) consistent mass of beam elements of lengths h."""
    m = w["mass_per_length"] * h / 420.0
    one, h2 = np.ones_like(h), h * h
    base = np.array([[156 * one, 22 * h, 54 * one, -13 * h],
                     [22 * h, 4 * h2, 13 * h, -3 * h2],
                     [54 * one, 13 * h, 156 * one, -22 * h],
                     [-13 * h, -3 * h2, -22 * h, 4 * h2]])
    return np.moveaxis(m * base, 2, 0)


def element_weight(w: dict[str, float], h: Array, g: float) -> Array:
    """(E, 4) consistent load of the elements' own weight (downward)."""
    q = -w["mass_per_length"] * g * h
    return np.stack([q / 2, q * h / 12, q / 2, -q * h / 12], axis=1)


def shape(h: float, xi: float) -> tuple[float, float, float, float]:
    """Hermite shape functions at xi in [0, 1] of an element of length h."""
    x2, x3 = xi * xi, xi * xi * xi
    return (1.0 - 3.0 * x2 + 2.0 * x3, h * (xi - 2.0 * x2 + x3), 3.0 * x2 - 2.0 * x3,
            h * (x3 - x2))


@dataclass
class Mesh:
    x: Array
    support_nodes: list[int]
    dropper_nodes: list[int]

    @classmethod
    def of(cls, cat: dict[str, Any]) -> Mesh:
        span, n_spans, h = cat["span_length"], cat["n_spans"], cat["element_length"]
        pos = cat["dropper_positions"]
        marks: list[tuple[float, int | None]] = [(i * span, None) for i in range(n_spans + 1)]
        marks += [(s * span + p, s * len(pos) + i) for s in range(n_spans)
                  for i, p in enumerate(pos)]
        marks.sort(key=lambda m: m[0])
        x, supports, droppers = [marks[0][0]], [0], [0] * (len(pos) * n_spans)
        for (a, _), (b, which) in zip(marks, marks[1:], strict=False):
            n = max(math.ceil((b - a) / h - 1e-9), 1)
            x += [b if k == n else a + (b - a) * k / n for k in range(1, n + 1)]
            if which is None:
                supports.append(len(x) - 1)
            else:
                droppers[which] = len(x) - 1
        return cls(np.array(x), supports, droppers)

    @property
    def n(self) -> int:
        return self.x.shape[0]

    def dofs(self, offset: int) -> Index:
        """(E, 4) full indices [w_j, turn_j, w_j+1, turn_j+1] of a wire's elements."""
        j = np.arange(self.n - 1)
        return np.stack([PER_NODE * j + offset, PER_NODE * j + offset + 1,
                         PER_NODE * (j + 1) + offset, PER_NODE * (j + 1) + offset + 1], axis=1)

    def locate(self, x: float, hint: int) -> tuple[int, float]:
        """The element holding x (searched from `hint`) and where in it, xi in [0, 1]."""
        last = self.n - 2
        j = min(hint, last)
        xs = self.x
        while j < last and x > xs[j + 1]:
            j += 1
        while j > 0 and x < xs[j]:
            j -= 1
        xi = min(max((x - xs[j]) / (xs[j + 1] - xs[j]), 0.0), 1.0)
        return j, xi


def assemble(n: int, rows: Array, cols: Array, vals: Array) -> sp.csc_matrix:
    return sp.csc_matrix(sp.coo_matrix((vals, (rows, cols)), shape=(n, n)))


def element_entries(dofs: Index, mats: Array, numbering: Index) -> tuple[Any, ...]:
    """COO entries of element matrices on the unknowns `numbering` keeps (-1: not one)."""
    r = numbering[np.repeat(dofs, 4, axis=1)].ravel()
    c = numbering[np.tile(dofs, (1, 4))].ravel()
    v = mats.reshape(-1)
    keep = (r >= 0) & (c >= 0)
    return r[keep], c[keep], v[keep]


# ------------------------------------------------------------------------------------------
# Statics
# ------------------------------------------------------------------------------------------


@dataclass
class Statics:
    mesh: Mesh
    q: Array                 # heights and slopes at rest, full indices
    dropper_length: Array
    dropper_tension: Array
    dropper_stiffness: Array

    def contact_height(self, x: float, hint: int) -> float:
        j, xi = self.mesh.locate(x, hint)
        n = shape(self.mesh.x[j + 1] - self.mesh.x[j], xi)
        i = PER_NODE * j
        q = self.q
        return n[0] * q[i] + n[1] * q[i + 1] + n[2] * q[i + 4] + n[3] * q[i + 5]


def hang_wire(cat: dict[str, Any], mesh: Mesh, offset: int, wire: str,
              prescribed: list[tuple[int, float]],
              loads: list[tuple[int, float]]) -> tuple[Array, Array]:
    """One wire at rest, its heights prescribed at some nodes: its full q, and the upward force
    each prescribed node needs."""
    w = cat[wire]
    n_full = PER_NODE * mesh.n
    fixed = np.full(n_full, np.nan)
    for node, hgt in prescribed:
        fixed[PER_NODE * node + offset] = hgt
    is_fixed = ~np.isnan(fixed)
    mine = np.zeros(n_full, bool)
    mine[offset::PER_NODE] = mine[offset + 1::PER_NODE] = True
    free = mine & ~is_fixed
    numbering = np.full(n_full, -1)
    numbering[free] = np.arange(free.sum())
    h = np.diff(mesh.x)
    dofs = mesh.dofs(offset)
    k = element_stiffness(w, h)
    f = element_weight(w, h, cat["gravity"])
    u_p = np.where(is_fixed, fixed, 0.0)
    load = np.zeros(n_full)
    np.add.at(load, dofs, f - np.einsum("erc,ec->er", k, u_p[dofs]))
    for node, force in loads:
        load[PER_NODE * node + offset] += force
    kk = assemble(int(free.sum()), *element_entries(dofs, k, numbering))
    q = u_p.copy()
    q[free] = splu(kk).solve(load[free])
    need = np.zeros(n_full)
    np.add.at(need, dofs, np.einsum("erc,ec->er", k, q[dofs]) - f)
    for node, force in loads:
        need[PER_NODE * node + offset] -= force
    return q, np.array([need[PER_NODE * node + offset] for node, _ in prescribed])


def statics(cat: dict[str, Any]) -> Statics:
    """The catenary at rest, as ``panto_core::fe::static_state``."""
    mesh = Mesh.of(cat)
    g = cat["gravity"]
    drop = cat["dropper"]
    span, presag = cat["span_length"], cat["presag"]

    def presag_height(x: float) -> float:
        xi = x - math.floor(x / span) * span
        return -4.0 * presag * xi * (span - xi) / (span * span)

    supports = [(n, 0.0) for n in mesh.support_nodes]
    droppers = [(n, presag_height(float(mesh.x[n]))) for n in mesh.dropper_nodes]
    nd = len(droppers)
    length = np.full(nd, cat["encumbrance"])
    for _ in range(LENGTH_PASSES):
        half = 0.5 * drop["mass_per_length"] * length * g
        contact_loads = [(droppers[d][0], -(half[d] + cat["clamp_mass_contact"] * g))
                         for d in range(nd)]
        qc, forces = hang_wire(cat, mesh, CONTACT_W, "contact_wire", supports + droppers,
                               contact_loads)
        tension = forces[len(supports):]
        if (tension <= 0).any():
            raise ValueError("a dropper is not taut at rest")
        messenger_loads = [(droppers[d][0], -(half[d] + cat["clamp_mass_messenger"] * g
                                              + tension[d])) for d in range(nd)]
        qm, _ = hang_wire(cat, mesh, MESSENGER_W, "messenger", supports, messenger_loads)
        q = qc.copy()
        q[MESSENGER_W::PER_NODE] = qm[MESSENGER_W::PER_NODE]
        q[MESSENGER_W + 1::PER_NODE] = qm[MESSENGER_W + 1::PER_NODE]
        nodes = np.array(mesh.dropper_nodes)
        gap = (cat["encumbrance"] + q[PER_NODE * nodes + MESSENGER_W]
               - q[PER_NODE * nodes + CONTACT_W])
        if "axial_stiffness" in drop:
            ea = drop["axial_stiffness"]
            length = gap * ea / (ea + tension)
            stiffness = ea / length
        else:
            length = gap - tension / drop["stiffness"]
            stiffness = np.full(nd, float(drop["stiffness"]))
        if (length <= 0).any():
            raise ValueError("a dropper has no length at rest")
    return Statics(mesh, q, length, tension, stiffness)


# ------------------------------------------------------------------------------------------
# The assembled system
# ------------------------------------------------------------------------------------------


@dataclass
class System:
    numbering: Index          # reduced index of each full index, -1 for the anchors' heights
    stiffness: sp.csc_matrix
    mass: sp.csc_matrix
    dropper_c: Index          # reduced index of each dropper's contact and messenger heights
    dropper_m: Index

    @property
    def order(self) -> int:
        return self.stiffness.shape[0]

    def taps(self, mesh: Mesh, x: float, hint: int) -> tuple[Index, Array, int]:
        """Rows and shape values that read the contact wire's height at x, and its element."""
        j, xi = mesh.locate(x, hint)
        n = shape(mesh.x[j + 1] - mesh.x[j], xi)
        rows = self.numbering[[PER_NODE * j, PER_NODE * j + 1, PER_NODE * j + 4,
                               PER_NODE * j + 5]]
        keep = rows >= 0
        return rows[keep], np.array(n)[keep], j


def system(cat: dict[str, Any], st: Statics) -> System:
    mesh = st.mesh
    n_full = PER_NODE * mesh.n
    anchored = np.zeros(n_full, bool)
    for node in (0, mesh.n - 1):
        anchored[PER_NODE * node + CONTACT_W] = anchored[PER_NODE * node + MESSENGER_W] = True
    numbering = np.full(n_full, -1)
    numbering[~anchored] = np.arange(int((~anchored).sum()))
    n = int((~anchored).sum())
    h = np.diff(mesh.x)
    kr: list[Any] = []
    kc: list[Any] = []
    kv: list[Any] = []
    mr: list[Any] = []
    mc: list[Any] = []
    mv: list[Any] = []
    for offset, wire in ((CONTACT_W, "contact_wire"), (MESSENGER_W, "messenger")):
        dofs = mesh.dofs(offset)
        for (r, c, v), (rr, cc, vv) in ((element_entries(dofs, element_stiffness(cat[wire], h),
                                                         numbering), (kr, kc, kv)),
                                        (element_entries(dofs, element_mass(cat[wire], h),
                                                         numbering), (mr, mc, mv))):
            rr.append(r)
            cc.append(c)
            vv.append(v)
    inner = np.array(mesh.support_nodes[1:-1], dtype=int)
    sc = numbering[PER_NODE * inner + CONTACT_W]
    sm = numbering[PER_NODE * inner + MESSENGER_W]
    ones = np.ones(inner.shape[0])
    kr += [sc, sm]
    kc += [sc, sm]
    kv += [cat["steady_arm"]["stiffness"] * ones, cat["messenger_support_stiffness"] * ones]
    mr += [sc]
    mc += [sc]
    mv += [cat["steady_arm"]["mass"] * ones]
    nodes = np.array(mesh.dropper_nodes)
    dc = numbering[PER_NODE * nodes + CONTACT_W]
    dm = numbering[PER_NODE * nodes + MESSENGER_W]
    assert (dc >= 0).all() and (dm >= 0).all()
    kd = st.dropper_stiffness
    kr += [dc, dm, dc, dm]
    kc += [dc, dm, dm, dc]
    kv += [kd, kd, -kd, -kd]
    half = 0.5 * cat["dropper"]["mass_per_length"] * st.dropper_length
    mr += [dc, dm]
    mc += [dc, dm]
    mv += [half + cat["clamp_mass_contact"], half + cat["clamp_mass_messenger"]]
    stiffness = assemble(n, np.concatenate(kr), np.concatenate(kc), np.concatenate(kv))
    mass = assemble(n, np.concatenate(mr), np.concatenate(mc), np.concatenate(mv))
    return System(numbering, stiffness, mass, dc, dm)


def rayleigh(d: dict[str, float]) -> tuple[float, float]:
    if "alpha" in d:
        return d["alpha"], d["beta"]
    w1, w2 = 2.0 * math.pi * d["f_low"], 2.0 * math.pi * d["f_high"]
    return 2.0 * d["ratio"] * w1 * w2 / (w1 + w2), 2.0 * d["ratio"] / (w1 + w2)


def newmark(dt: float) -> tuple[float, ...]:
    return (1.0 / (BETA * dt * dt), GAMMA / (BETA * dt), 1.0 / (BETA * dt),
            1.0 / (2.0 * BETA) - 1.0, GAMMA / BETA - 1.0, dt / 2.0 * (GAMMA / BETA - 2.0))


# ------------------------------------------------------------------------------------------
# The passage
# ------------------------------------------------------------------------------------------


def chain_of(panto: dict[str, Any]) -> tuple[Array, Array, Array, float] | None:
    """Masses, stiffnesses, dampings and static force of a lumped chain (None: a force)."""
    kind = panto["kind"]
    if kind == "force":
        return None
    n = {"two_mass": 2, "three_mass": 3}.get(kind)
    if n is None:
        raise NotImplementedError(f"the peer has no {kind!r} pantograph")
    pick = [(f"m{i}", f"k{i}", f"c{i}") for i in range(1, n + 1)]
    return (np.array([panto[m] for m, _, _ in pick], float),
            np.array([panto[k] for _, k, _ in pick], float),
            np.array([panto[c] for _, _, c in pick], float), float(panto["static_force"]))


def chain_matrix(v: Array) -> Array:
    n = v.shape[0]
    m = np.zeros((n, n))
    for i in range(n):
        m[i, i] += v[i]
        if i + 1 < n:
            m[i + 1, i + 1] += v[i]
            m[i, i + 1] -= v[i]
            m[i + 1, i] -= v[i]
    return m


def chain_at_rest(chain: tuple[Array, Array, Array, float], wire: float, k_s: float
                  ) -> tuple[Array, Array, Array, Array, Array, Array]:
    """A chain at rest on the wire at height `wire` [m] through the penalty spring k_s: its
    heights z, accelerations (its springs' preloads against its constant forces), mass,
    damping and stiffness matrices and constant forces Fp."""
    masses, ks, cs, f0 = chain
    npm = masses.shape[0]
    z = np.zeros(npm)
    z[0] = wire + f0 / k_s
    for i in range(1, npm):
        z[i] = z[i - 1] + f0 / ks[i - 1]
    Mp, Cp, Kp = np.diag(masses), chain_matrix(cs), chain_matrix(ks)
    Fp = np.zeros(npm)
    Fp[-1] = f0 + ks[-1] * z[-1]
    fc = Fp - Kp @ z
    fc[0] -= f0
    return z, np.linalg.inv(Mp) @ fc, Mp, Cp, Kp, Fp


class Banded:
    """A symmetric positive definite matrix's banded Cholesky factor (LAPACK dpbtrf through
    ``scipy.linalg.cholesky_banded``; the node-by-node numbering makes the matrix banded, its
    half-bandwidth 5), solved by ``cho_solve_banded`` (dpbtrs)."""

    def __init__(self, a: sp.csc_matrix) -> None:
        coo = a.tocoo()
        upper = coo.row <= coo.col
        r, c, v = coo.row[upper], coo.col[upper], coo.data[upper]
        bw = int(np.max(c - r))
        ab = np.zeros((bw + 1, a.shape[0]))
        np.add.at(ab, (bw + r - c, c), v)
        self.factor = cholesky_banded(ab, lower=False, check_finite=False)

    def solve(self, b: Array) -> Array:
        return cho_solve_banded((self.factor, False), b, check_finite=False)


def factorise(a: sp.csc_matrix, solver: str) -> Any:
    """A factor of `a` with a ``solve(b)``: "banded" (Cholesky, LAPACK) or "splu" (SuperLU in
    the natural order, no pivoting: the matrix is symmetric positive definite)."""
    if solver == "banded":
        return Banded(a)
    if solver == "splu":
        return splu(a, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True})
    raise ValueError(f"solver must be 'banded' or 'splu', got {solver!r}")


class NewmarkMatrix:
    """The catenary's Newmark matrix A = ck K + cm M at step dt, and A less the stiffness and
    beta K damping of a set of slack droppers."""

    def __init__(self, cat: dict[str, Any], st: Statics, sysm: System, dt: float) -> None:
        a0, a1 = newmark(dt)[:2]
        alpha, beta = rayleigh(cat["damping"])
        self.ck = 1.0 + a1 * beta
        self.taut = (self.ck * sysm.stiffness + (a0 + a1 * alpha) * sysm.mass).tocsc()
        dc, dm, kd = sysm.dropper_c, sysm.dropper_m, st.dropper_stiffness
        self.n = sysm.order
        self.rows, self.cols = np.concatenate([dc, dm, dc, dm]), np.concatenate([dc, dm, dm, dc])
        self.vals = np.concatenate([kd, kd, -kd, -kd])

    def less(self, slack: Array) -> sp.csc_matrix:
        """A with the droppers `slack` (a mask) slack."""
        if not slack.any():
            return self.taut
        w = np.tile(slack.astype(float), 4)
        return (self.taut - self.ck * assemble(self.n, self.rows, self.cols,
                                               self.vals * w)).tocsc()


def newmark_history(x: Array, v: Array, a: Array, c: tuple[float, ...]) -> tuple[Array, Array]:
    """A chain's Newmark history, with the coefficients `c` of ``newmark``: hm = a0 x + a2 v +
    a3 a (what its mass carries into the step) and hc = a1 x + a4 v + a5 a (its damping's)."""
    return c[0] * x + c[2] * v + c[3] * a, c[1] * x + c[4] * v + c[5] * a


def newmark_advance(q: Array, x: Array, v: Array, a: Array, c: tuple[float, ...],
                    dt: float) -> tuple[Array, Array, Array]:
    """Displacement, velocity and acceleration after a step of `dt` [s] from (x, v, a), its
    solve having given the displacement `q` (coefficients `c` of ``newmark``)."""
    an = c[0] * (q - x) - c[2] * v - c[3] * a
    return q, v + dt * ((1.0 - GAMMA) * a + GAMMA * an), an


class CatenaryPassage:
    """The catenary's side of a passage, as ``simulate`` and ``simulate_train`` both step it:
    its statics, system and Newmark matrix, the run's steps, each step's history force, and
    the slack droppers' forces and which droppers go slack."""

    def __init__(self, cat: dict[str, Any], run: dict[str, Any]) -> None:
        self.st = statics(cat)
        self.sysm = system(cat, self.st)
        self.n = self.sysm.order
        self.dt, self.speed, self.start = run["dt"], run["speed"], run["start"]
        self.k_s = run["contact_stiffness"]
        self.steps = max(round(run["distance"] / (self.speed * self.dt)), 1)
        self.c = newmark(self.dt)
        self.matrix = NewmarkMatrix(cat, self.st, self.sysm, self.dt)
        a0, a1, a2, a3, a4, a5 = self.c
        alpha, beta = rayleigh(cat["damping"])
        # History: M p + K r, p = hm + alpha hc and r = beta hc with hm = a0 u + a2 v + a3 a
        # and hc = a1 u + a4 v + a5 a (C = alpha M + beta K).
        self._p = (a0 + alpha * a1, a2 + alpha * a4, a3 + alpha * a5)
        self._r = (beta * a1, beta * a4, beta * a5)
        self._mk = sp.hstack([self.sysm.mass, self.sysm.stiffness]).tocsr()  # one product

    def position(self, k: int) -> float:
        """The run's position at step `k` [m]."""
        return self.start + self.speed * self.dt * k

    def history(self, u: Array, v: Array, a: Array) -> tuple[Array, Array]:
        """The step's history force M p + K r from the state (u, v, a) before it, and r."""
        (pu, pv, pa), (ru, rv, ra) = self._p, self._r
        p = pu * u + pv * v + pa * a
        r = ru * u + rv * v + ra * a
        return self._mk @ np.concatenate([p, r]), r

    def add_slack_forces(self, rhs: Array, slack: Array, r: Array) -> None:
        """Adds to `rhs` the forces of the droppers `slack` (a mask): each gives back its
        static tension, less the share of the history r its stiffness no longer takes."""
        if slack.any():
            s_idx = np.flatnonzero(slack)
            dc, dm = self.sysm.dropper_c[s_idx], self.sysm.dropper_m[s_idx]
            back = (self.st.dropper_tension[s_idx]
                    - self.st.dropper_stiffness[s_idx] * (r[dm] - r[dc]))
            np.add.at(rhs, dc, -back)
            np.add.at(rhs, dm, back)

    def slack(self, q: Array) -> Array:
        """Which droppers are slack (their tension below zero) at the displacement `q`."""
        dc, dm = self.sysm.dropper_c, self.sysm.dropper_m
        return self.st.dropper_tension + self.st.dropper_stiffness * (q[dm] - q[dc]) < 0.0


def simulate(cat: dict[str, Any], panto: dict[str, Any], run: dict[str, Any],
             solver: str = "banded") -> RunResult:
    """The passage, as ``pantors.fe.simulate`` runs it (same arguments, same record); `solver`
    factors the effective matrix ("banded" or "splu", see ``factorise``)."""
    cp = CatenaryPassage(cat, run)
    st, sysm, n, mesh, k_s = cp.st, cp.sysm, cp.n, cp.st.mesh, cp.k_s
    every = int(run.get("record_every", 1))
    a0, a1 = cp.c[:2]

    def factor(slack: Array) -> Any:
        return factorise(cp.matrix.less(slack), solver)

    # Start: the catenary at rest under the static force, every dropper taut.
    x0 = cp.start
    chain = chain_of(panto)
    f0 = chain[3] if chain is not None else float(panto["force"])
    rows, vals, element = sysm.taps(mesh, x0, 0)
    rhs0 = np.zeros(n)
    rhs0[rows] += f0 * vals
    u = factorise(sysm.stiffness.tocsc(), solver).solve(rhs0)
    v, a = np.zeros(n), np.zeros(n)
    wire = st.contact_height(x0, 0) + float(vals @ u[rows])
    if chain is not None:
        z, za, Mp, Cp, Kp, Fp = chain_at_rest(chain, wire, k_s)
        zv = np.zeros(z.shape[0])
        inv = np.linalg.inv(Kp + Cp * a1 + Mp * a0)
        zp = inv[:, 0].copy()
        head = z[0]
    else:
        head = math.nan
    support_rows = np.array([sysm.numbering[PER_NODE * s + CONTACT_W]
                             for s in mesh.support_nodes])
    sup_keep = support_rows >= 0
    sup_idx = support_rows[sup_keep]
    slack = np.zeros(sysm.dropper_c.shape[0], bool)
    lu = factor(slack)
    generation = 0
    touching = True
    cache_key: tuple[int, int] = (-1, -1)
    cols = np.zeros((n, 4))
    force = f0
    rec: dict[str, list[Any]] = {k: [] for k in (
        "time", "position", "contact_force", "head", "wire_at_contact", "support_uplift",
        "slack")}

    def record(k: int) -> None:
        rec["time"].append(k * cp.dt)
        rec["position"].append(cp.position(k))
        rec["contact_force"].append(force)
        rec["head"].append(head)
        rec["wire_at_contact"].append(wire)
        up = np.zeros(support_rows.shape[0])
        up[sup_keep] = u[sup_idx]
        rec["support_uplift"].append(up)
        rec["slack"].append(int(slack.sum()))

    record(0)
    diverged = None
    for k in range(1, cp.steps + 1):
        x = cp.position(k)
        rows, vals, element = sysm.taps(mesh, x, element)
        w_s = st.contact_height(x, element)
        history, r = cp.history(u, v, a)
        if chain is not None:
            hmp, hcp = newmark_history(z, zv, za, cp.c)
            yp = inv @ (Fp + Mp @ hmp + Cp @ hcp)
        passes = 0
        while True:
            passes += 1
            rhs = history.copy()
            cp.add_slack_forces(rhs, slack, r)
            if chain is None:
                rhs[rows] += f0 * vals
                qc, qp, fs = lu.solve(rhs), np.zeros(0), f0
            else:
                y = lu.solve(rhs)
                if not touching:
                    qc, qp, fs = y, yp, 0.0
                else:
                    if cache_key != (element, generation):
                        e = np.zeros((n, rows.shape[0]))
                        e[rows, np.arange(rows.shape[0])] = 1.0
                        cols = lu.solve(e)
                        cache_key = (element, generation)
                    zc = cols @ (-vals)
                    nz = -float(vals @ zc[rows]) + zp[0]
                    s = -float(vals @ y[rows]) + yp[0] + k_s * w_s * nz
                    shift = k_s * w_s - k_s * s / (1.0 + k_s * nz)
                    qc = y + shift * zc
                    qp = yp + zp * shift
                    fs = k_s * ((-float(vals @ qc[rows]) + qp[0]) - w_s)
            changed = False
            if chain is not None:
                gap = qp[0] - w_s - float(vals @ qc[rows])
                now = fs >= 0.0 if touching else gap > 0.0
                changed = now != touching
                touching = now
            new_slack = cp.slack(qc)
            if (new_slack != slack).any():
                slack = new_slack
                lu = factor(slack)
                generation += 1
                changed = True
            if not changed or passes >= MAX_PASSES:
                fs = max(fs, 0.0)
                break
        on_wire = 0.0 if (chain is not None and not touching) else fs
        u, v, a = newmark_advance(qc, u, v, a, cp.c, cp.dt)
        if chain is not None:
            z, zv, za = newmark_advance(qp, z, zv, za, cp.c, cp.dt)
            head = z[0]
        force = on_wire
        wire = w_s + float(vals @ u[rows])
        if not math.isfinite(float(qc.sum())):
            diverged = k * cp.dt
            break
        if k % every == 0:
            record(k)
    support_x = np.array([i * cat["span_length"] for i in range(cat["n_spans"] + 1)])
    return RunResult(
        time=np.array(rec["time"]), position=np.array(rec["position"]),
        contact_force=np.array(rec["contact_force"]), head=np.array(rec["head"]),
        wire_at_contact=np.array(rec["wire_at_contact"]), support_x=support_x,
        support_uplift=np.array(rec["support_uplift"]),
        slack_droppers=np.array(rec["slack"], dtype=np.int64),
        slack_changes=generation, steps=cp.steps, diverged_at=diverged)


def simulate_train(cat: dict[str, Any], pantos: list[tuple[float, dict[str, Any]]],
                   run: dict[str, Any]) -> list[dict[str, Array]]:
    """Several passive chains on the wire, each `behind` [m] behind the run's position, with
    no low-rank algebra at all: each pass of each step assembles the whole coupled system
    (the catenary's Newmark matrix less the slack droppers, every chain's, and each touching
    head's penalty terms k_s n n^T between its taps and its head) and solves it directly
    (SuperLU). pantors solves the same system by Woodbury on cached columns of one factor;
    this is its independent check. One record dict per chain: time, position,
    contact_force, head."""
    cp = CatenaryPassage(cat, run)
    st, sysm, n, mesh, k_s = cp.st, cp.sysm, cp.n, cp.st.mesh, cp.k_s
    start, a0, a1 = cp.start, *cp.c[:2]
    chains = []
    rhs0 = np.zeros(n)
    for behind, panto in pantos:
        chain = chain_of(panto)
        assert chain is not None, "the train check runs chains"
        rows, vals, element = sysm.taps(mesh, start - behind, 0)
        rhs0[rows] += chain[3] * vals
        chains.append({"behind": behind, "spec": chain, "element": element})
    u = factorise(sysm.stiffness.tocsc(), "splu").solve(rhs0)
    v, a = np.zeros(n), np.zeros(n)
    offset = n
    for c in chains:
        rows, vals, _ = sysm.taps(mesh, start - c["behind"], 0)
        wire = st.contact_height(start - c["behind"], 0) + float(vals @ u[rows])
        z, za, Mp, Cp, Kp, Fp = chain_at_rest(c["spec"], wire, k_s)
        c.update(z=z, zv=np.zeros(z.shape[0]), za=za, Mp=Mp, Cp=Cp, Kp=Kp, Fp=Fp,
                 Ap=Kp + Cp * a1 + Mp * a0, offset=offset, touching=True, force=c["spec"][3])
        offset += z.shape[0]
    total = offset
    slack = np.zeros(sysm.dropper_c.shape[0], bool)
    rec = [{k: [] for k in ("time", "position", "contact_force", "head")} for _ in chains]

    def record(k: int) -> None:
        for c, r in zip(chains, rec, strict=True):
            r["time"].append(k * cp.dt)
            r["position"].append(start - c["behind"] + cp.speed * cp.dt * k)
            r["contact_force"].append(c["force"])
            r["head"].append(c["z"][0])

    record(0)
    for k in range(1, cp.steps + 1):
        x = cp.position(k)
        history, r = cp.history(u, v, a)
        for c in chains:
            c["rows"], c["vals"], c["element"] = sysm.taps(mesh, x - c["behind"], c["element"])
            c["w"] = st.contact_height(x - c["behind"], c["element"])
            hmp, hcp = newmark_history(c["z"], c["zv"], c["za"], cp.c)
            c["rhs"] = c["Fp"] + c["Mp"] @ hmp + c["Cp"] @ hcp
        passes = 0
        while True:
            passes += 1
            rhs = np.zeros(total)
            rhs[:n] = history
            cp.add_slack_forces(rhs, slack, r)
            a_cat = cp.matrix.less(slack)
            blocks_r, blocks_c, blocks_v = [], [], []
            for c in chains:
                o, npm = c["offset"], c["Ap"].shape[0]
                ii, jj = np.meshgrid(np.arange(npm), np.arange(npm), indexing="ij")
                blocks_r.append((o + ii).ravel())
                blocks_c.append((o + jj).ravel())
                blocks_v.append(c["Ap"].ravel())
                rhs[o:o + npm] = c["rhs"]
                if c["touching"]:
                    # k_s (n.q - w)^2 / 2 with n.q = head - N u: its gradient into the rhs.
                    rows, vals, head = c["rows"], c["vals"], o
                    ri, rj = np.meshgrid(rows, rows, indexing="ij")
                    blocks_r += [ri.ravel(), rows, np.full(rows.shape, head), [head]]
                    blocks_c += [rj.ravel(), np.full(rows.shape, head), rows, [head]]
                    blocks_v += [k_s * np.outer(vals, vals).ravel(), -k_s * vals, -k_s * vals,
                                 [k_s]]
                    rhs[rows] -= k_s * c["w"] * vals
                    rhs[head] += k_s * c["w"]
            extra = sp.coo_matrix((np.concatenate([np.asarray(b, float) for b in blocks_v]),
                                   (np.concatenate([np.asarray(b) for b in blocks_r]),
                                    np.concatenate([np.asarray(b) for b in blocks_c]))),
                                  shape=(total, total))
            big = sp.block_diag([a_cat, sp.csc_matrix((total - n, total - n))]) + extra
            q = splu(big.tocsc()).solve(rhs)
            qc = q[:n]
            changed = False
            for c in chains:
                o, npm = c["offset"], c["Ap"].shape[0]
                c["qp"] = q[o:o + npm]
                gap = c["qp"][0] - c["w"] - float(c["vals"] @ qc[c["rows"]])
                c["fs"] = k_s * gap if c["touching"] else 0.0
                now = c["fs"] >= 0.0 if c["touching"] else gap > 0.0
                changed |= now != c["touching"]
                c["touching"] = now
            new_slack = cp.slack(qc)
            if (new_slack != slack).any():
                slack = new_slack
                changed = True
            if not changed or passes >= MAX_PASSES:
                break
        u, v, a = newmark_advance(qc, u, v, a, cp.c, cp.dt)
        for c in chains:
            c["z"], c["zv"], c["za"] = newmark_advance(c["qp"], c["z"], c["zv"], c["za"], cp.c,
                                                       cp.dt)
            c["force"] = max(c["fs"], 0.0) if c["touching"] else 0.0
        record(k)
    return [{k: np.array(val) for k, val in r.items()} for r in rec]


# ------------------------------------------------------------------------------------------
# Inputs, check and timing
# ------------------------------------------------------------------------------------------


def inputs(n_spans: int | None, speed_kmh: float, distance: float | None,
           element_length: float | None = None) -> tuple[Any, Any, dict[str, Any]]:
    """simple_55m (with n_spans spans), en50318_2002 and the en50318 run settings at speed,
    from the first support over `distance` [m] (default: to half a span before the last
    support, as en50318.validate runs)."""
    cat = fe.catenary("simple_55m")
    if n_spans is not None:
        cat = cat.replace(n_spans=n_spans, why="fe_peer_scipy.py")
    if element_length is not None:
        cat = cat.replace(element_length=element_length, why="fe_peer_scipy.py")
    length = cat.span_length * cat.n_spans
    run = {**fe.run_settings("en50318").to_core(), "speed": speed_kmh / 3.6, "start": 0.0,
           "distance": length - 0.5 * cat.span_length if distance is None else distance}
    return cat, fe.pantograph("en50318_2002"), run


def rel(a: float | Array, b: float | Array) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


def check(n_spans: int = 4, distance: float | None = None, speed_kmh: float = 300.0,
          solver: str = "banded", floor: bool = True, verbose: bool = True) -> dict[str, float]:
    """Runs pantors and the peer on `n_spans` spans of simple_55m at `speed_kmh` from the
    first support over `distance` [m] (default: to half a span before the last support); the
    largest relative differences: of the statics, of each record (max |d| / max |ref|: the
    contact-force history first), and of each EN 50318 statistic over the middle spans
    (|d| / |ref|, when the run passes them). With `floor`, also the peer against itself with
    its other solver: the rounding floor of the scheme (another factor, another rounding)."""
    cat, panto, run = inputs(n_spans, speed_kmh, distance)
    spec = cat.to_core()
    ref_st = fe.static(cat)
    st = statics(spec)
    out = {
        "static contact wire": rel(st.q[CONTACT_W::PER_NODE], ref_st.contact_wire),
        "static messenger": rel(cat.encumbrance + st.q[MESSENGER_W::PER_NODE],
                                ref_st.messenger),
        "dropper length": rel(st.dropper_length, ref_st.dropper_length),
        "dropper tension": rel(st.dropper_tension, ref_st.dropper_tension),
    }
    ref = fe.simulate(cat, panto, run)
    mine = simulate(spec, panto.to_core(), run, solver)
    values: dict[str, str] = {}
    assert mine.time.shape == ref.time.shape, (mine.time.shape, ref.time.shape)
    out["contact force"] = rel(mine.contact_force, ref.contact_force)
    out["head"] = rel(mine.head, ref.head)
    out["wire at contact"] = rel(mine.wire_at_contact, ref.wire_at_contact)
    out["support uplift"] = rel(mine.support_uplift, ref.support_uplift)
    i, j = en50318.middle_supports(cat.n_spans)
    stretch = (float(ref.support_x[i]), float(ref.support_x[j]))
    if run["start"] + run["distance"] >= stretch[1]:
        a, b = en50318.statistics(mine, stretch), en50318.statistics(ref, stretch)
        for m in en50318.METRICS:
            va, vb = getattr(a, m), getattr(b, m)
            out[f"stat {m}"] = abs(va - vb) / max(abs(vb), 1e-300) if va != vb else 0.0
            values[f"stat {m}"] = f"pantors {vb:.6g}, |d| {abs(va - vb):.1e}"
    if floor:
        other = simulate(spec, panto.to_core(), run, "splu" if solver == "banded" else "banded")
        values["peer vs peer"] = "contact force, the peer's two solvers against each other"
        out["peer vs peer"] = rel(other.contact_force, mine.contact_force)
    if verbose:
        print(f"{cat.n_spans} spans, {speed_kmh:g} km/h, {run['distance']:g} m, "
              f"{ref.steps} steps; slack droppers at most {ref.slack_droppers.max()} "
              f"(peer {mine.slack_droppers.max()}), slack-set changes {ref.slack_changes} "
              f"(peer {mine.slack_changes}), records with no contact "
              f"{int((ref.contact_force == 0).sum())} (peer "
              f"{int((mine.contact_force == 0).sum())})")
        for key, val in out.items():
            print(f"  {key:24s} {val:.2e}   {values.get(key, '')}")
        top = max(v for k, v in out.items() if k != "peer vs peer")
        print(f"largest relative difference, peer ({solver}) against pantors: {top:.2e}")
    return out


def timing(speed_kmh: float = 300.0, solver: str = "banded") -> None:
    """One 10-span EN 50318 passage, pantors and the peer once each."""
    cat, panto, run = inputs(None, speed_kmh, None)
    spec, pspec = cat.to_core(), panto.to_core()
    t = time.perf_counter()
    ref = fe.simulate(cat, panto, run)
    t_pantors = time.perf_counter() - t
    t = time.perf_counter()
    mine = simulate(spec, pspec, run, solver)
    t_peer = time.perf_counter() - t
    real = run["distance"] / run["speed"]
    dofs = int(system(spec, statics(spec)).order)
    print(f"simple_55m, {cat.n_spans} spans, {speed_kmh:g} km/h, {run['distance']:g} m, "
          f"element {cat.element_length:g} m ({dofs} unknowns), dt {run['dt']:g} s, "
          f"{ref.steps} steps, slack-set changes {ref.slack_changes} "
          f"(peer {mine.slack_changes})")
    print(f"  pantors            {t_pantors:8.2f} s")
    print(f"  numpy/scipy peer   {t_peer:8.2f} s ({solver})")
    print(f"  peer / pantors     {t_peer / t_pantors:8.1f}")
    print(f"  real time          {real:8.2f} s (distance / speed)")
    i, j = en50318.middle_supports(cat.n_spans)
    stretch = (float(ref.support_x[i]), float(ref.support_x[j]))
    sa, sb = en50318.statistics(mine, stretch), en50318.statistics(ref, stretch)
    worst = max(abs(getattr(sa, m) - getattr(sb, m)) / max(abs(getattr(sb, m)), 1e-300)
                for m in en50318.METRICS if getattr(sb, m) != getattr(sa, m)) if any(
        getattr(sb, m) != getattr(sa, m) for m in en50318.METRICS) else 0.0
    print(f"  agreement: contact force max |dF| / max |F| "
          f"{rel(mine.contact_force, ref.contact_force):.1e}, EN 50318 statistics (spans "
          f"{i + 1}-{j}) largest |d| / |ref| {worst:.1e}")
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"  CPU: {cpu_model()}, {os.cpu_count()} logical CPUs, load average {load}")


PANTORS_REPEATS = 3
#: The pack's passages: the same pantograph pressing with these static forces [N] (a spread a
#: Monte Carlo over the uplift would draw; chosen: 110-145 N around EN 50318's 120 N).
PACK_FORCES = tuple(110.0 + 5.0 * i for i in range(8))


def pack_passages(panto: Any, run: dict[str, Any]) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """PACK_FORCES' passages of `panto` over `run`."""
    return [({**panto.to_core(), "static_force": f}, run) for f in PACK_FORCES]


def time_pack(cat: Any, panto: Any, run: dict[str, Any], lanes: int | None,
              workers: int) -> float:
    """Wall time of the pack of PACK_FORCES' passages in one call [s]."""
    t = time.perf_counter()
    fe.simulate_pack(cat, pack_passages(panto, run), lanes=lanes, workers=workers)
    return time.perf_counter() - t


def write_benchmarks(speed_kmh: float = 300.0) -> None:
    """The peer table of BENCHMARKS.md, in one run: pantors (median of PANTORS_REPEATS
    passages), then the banded and the SuperLU peer once each, then pantors again (the
    machine is shared: the two pantors medians bracket the peers)."""
    cat, panto, run = inputs(None, speed_kmh, None)
    spec, pspec = cat.to_core(), panto.to_core()
    load_before = os.getloadavg()

    def pantors_median() -> tuple[float, Any]:
        times, ref = [], None
        for _ in range(PANTORS_REPEATS):
            t = time.perf_counter()
            ref = fe.simulate(cat, panto, run)
            times.append(time.perf_counter() - t)
        return sorted(times)[len(times) // 2], ref

    before, ref = pantors_median()
    peers = {}
    for solver in ("banded", "splu"):
        t = time.perf_counter()
        mine = simulate(spec, pspec, run, solver)
        peers[solver] = (time.perf_counter() - t, mine)
        print(f"{solver}: {peers[solver][0]:.2f} s", flush=True)
    after, _ = pantors_median()
    packs = {key: time_pack(cat, panto, run, *key) for key in ((1, 1), (None, 1), (None, 0))}
    print(f"packs: {packs}", flush=True)
    mid = 0.5 * (before + after)
    real = run["distance"] / run["speed"]
    dofs = int(system(spec, statics(spec)).order)
    i, j = en50318.middle_supports(cat.n_spans)
    stretch = (float(ref.support_x[i]), float(ref.support_x[j]))
    banded = peers["banded"][1]
    sa, sb = en50318.statistics(banded, stretch), en50318.statistics(ref, stretch)
    worst = max(abs(getattr(sa, m) - getattr(sb, m)) / max(abs(getattr(sb, m)), 1e-300)
                for m in en50318.METRICS)
    names = {"banded": "scipy peer, banded Cholesky (LAPACK `cholesky_banded`)",
             "splu": "scipy peer, SuperLU (natural order)"}
    rows = [f"| {names[k]} | {t:.2f} | {t / mid:.1f} |" for k, (t, _) in peers.items()]
    text = "\n".join([
        "## The FE catenary against the scipy peer a user would write (issue 20)",
        "",
        f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, `python "
        f"benches/fe_peer_scipy.py --write`; load average before "
        f"{', '.join(f'{v:.2f}' for v in load_before)}; {machine()}.",
        "",
        f"One passage of the two-mass EN 50318 pantograph over {cat.n_spans} spans of "
        f"`simple_55m` ({run['distance']:g} m) at {speed_kmh:g} km/h, "
        f"{cat.element_length:g} m elements ({dofs} unknowns), dt = {run['dt']:g} s, "
        f"{ref.steps} steps, {ref.slack_changes} slack-set changes (the peer "
        f"refactors at each: {banded.slack_changes}); every step recorded, the Python call "
        "included. "
        f"pantors: median of {PANTORS_REPEATS} passages before the peers and "
        f"{PANTORS_REPEATS} after; each peer once. The peer is the same model in "
        f"numpy/scipy and agrees with pantors to "
        f"{rel(banded.contact_force, ref.contact_force):.1e} on the contact-force history "
        f"and {worst:.1e} on the EN 50318 figures (spans {i + 1}-{j}) in this run.",
        "",
        f"The pack: the same passage pressing with static forces of "
        f"{PACK_FORCES[0]:g}-{PACK_FORCES[-1]:g} N, one result each; a passage's bits do not "
        "depend on its pack (tested).",
        "",
        "| run | wall time [s] | against pantors |",
        "|---|---|---|",
        f"| pantors, before the peers | {before:.2f} | 1.0 |",
        f"| pantors, after the peers | {after:.2f} | 1.0 |",
        f"| pantors, {len(PACK_FORCES)} passages in one call on one core, one at a time "
        f"(lanes=1) | {packs[1, 1]:.2f} | {packs[1, 1] / mid:.1f} |",
        f"| pantors, {len(PACK_FORCES)} passages in one call on one core, side by side "
        f"(lanes={fe.pack_width(len(PACK_FORCES))}, this CPU's default) | "
        f"{packs[None, 1]:.2f} | {packs[None, 1] / mid:.1f} |",
        f"| pantors, {len(PACK_FORCES)} passages in one call on {os.cpu_count()} cores "
        f"(workers=0), side by side | {packs[None, 0]:.2f} | {packs[None, 0] / mid:.1f} |",
        *rows,
        f"| real time (distance / speed) | {real:.2f} | {real / mid:.1f} |",
    ])
    print(text)
    write_section(text, "<!-- fepeer:begin -->", "<!-- fepeer:end -->")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="the short agreement check")
    ap.add_argument("--time", action="store_true", help="time a 10-span passage")
    ap.add_argument("--write", action="store_true",
                    help="time pantors and both peers, and write BENCHMARKS.md's peer table")
    ap.add_argument("--spans", type=int, default=4, help="spans of the check (default 4)")
    ap.add_argument("--speed", type=float, default=300.0, help="train speed [km/h]")
    ap.add_argument("--solver", choices=("banded", "splu"), default="banded",
                    help="the peer's factor: banded Cholesky (default) or SuperLU")
    args = ap.parse_args()
    if args.write:
        write_benchmarks(args.speed)
        return
    if not (args.check or args.time):
        args.check = True
    if args.check:
        check(n_spans=args.spans, speed_kmh=args.speed, solver=args.solver)
    if args.time:
        timing(args.speed, args.solver)


if __name__ == "__main__":
    main()
