"""Thin typed wrappers of the core's FE catenary: the static state, the elasticity and a
pantograph's passage, each returning numpy arrays in SI units.

The core checks every value and raises ``InputError`` naming the field (``catenary.presag``,
``pantograph.m1``, ``run.dt``, ...); when the refused value came from a file, the message here
starts with that file.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _checks as check
from .. import _core
from ..errors import InputError, renamed
from .catenary_model import FeCatenary
from .data import DataSet, blaming, plain
from .pantograph_model import FePantograph
from .provenance import Provenanced

if TYPE_CHECKING:
    from ..model.results import Metrics
    from .en50318 import Statistics

Array = NDArray[np.float64]
Data = FeCatenary | FePantograph | DataSet | Mapping[str, Any]


def _core_function(name: str) -> Callable[..., Any]:
    # Looked up at the call, not imported: a build of the extension without the FE model still
    # loads the rest of pantors.
    fn = getattr(_core, name, None)
    if fn is None:
        raise RuntimeError(f"this build of pantors._core has no {name} (the FE catenary); "
                           "rebuild the extension")
    return fn


def _spec(data: Data) -> dict[str, Any]:
    if isinstance(data, (DataSet, Provenanced)):
        return dict(data.to_core())
    return plain(data)


@dataclass(frozen=True, eq=False)
class StaticResult:
    """The catenary at rest under gravity, with the dropper lengths that give the pre-sag.

    Attributes:
        x: node positions from the first support [m].
        contact_wire: contact-wire height at the nodes [m] (0 at the supports, below < 0).
        messenger: messenger height at the nodes [m], from the contact wire's support height
            (about the encumbrance at the supports).
        dropper_x: dropper positions [m].
        dropper_length: unstretched dropper lengths [m].
        dropper_tension: dropper tensions at rest [N].
        support_x: the n_spans + 1 support positions [m].
    """

    x: Array
    contact_wire: Array
    messenger: Array
    dropper_x: Array
    dropper_length: Array
    dropper_tension: Array
    support_x: Array


#: The channels of an active pantograph's firmware in a passage's record.
FIRMWARE_CHANNELS = ("states", "rho", "bias", "omega", "actuator_limited", "controller_states")


def _firmware_channels(raw: Mapping[str, Any]) -> dict[str, Any]:
    """The firmware channels of a raw record, or none (a passive chain, a moving force)."""
    rho = raw.get("rho")
    if rho is None or len(rho) == 0:
        return {}
    return {k: np.asarray(raw[k]) for k in FIRMWARE_CHANNELS}


@dataclass(frozen=True, eq=False)
class RunResult:
    """A pantograph's passage, N records.

    Attributes:
        time: record times [s], (N,).
        position: the pantograph's position from the first support [m], (N,).
        contact_force: the penalty contact force [N], (N,), >= 0 (0: contact lost).
        head: head displacement [m], (N,).
        wire_at_contact: contact-wire height at the contact point [m], (N,).
        support_x: support positions [m], (S,).
        support_uplift: the contact wire's displacement at each support from its static
            height [m], upward > 0, (N, S).
        slack_droppers: number of slack droppers per record, (N,).
        slack_changes: steps whose set of slack droppers changed (each a new low-rank
            correction of the all-taut factor, which is factored once a run).
        steps: time steps taken.
        diverged_at: time of the first step whose state was not finite [s], or None (the
            record stops there).
        command: an active pantograph's command u held over the step to each record [N],
            (N,) (``simulate_scenario``; None for the others).
        delivered: what its faulty actuator delivered over that step, rho u + f [N], (N,).
        states: the active pantograph's xbar = [chi (N s), x1' (m/s), x2' (m/s), x1 (m),
            x2 (m)] at each record, in the catenary's frame, (N, 5): what its firmware held and
            saw (chi is the firmware's own trapezoid sum of y_r - C x).
        rho, bias: its fault over the step to each record: rho and f [N], (N,).
        omega: the aerodynamic forces held over that step [omega_1 (frame), omega_2 (head)]
            [N], (N, 2).
        actuator_limited: an actuator limit bound over that step, (N,) bool.
        controller_states: its controller's own states, (N, CONTROLLER_STATES) (the adaptive
            FTC's k1_hat, k4_hat, k5_hat; zeros for the others).
        The firmware channels are None for a passive chain or a moving force.
        trailing: each trailing pantograph's passage (``Scenario.trailing``), nearest first:
            its own time, position, contact force, head, wire at contact and firmware
            channels, the catenary's channels (support uplift, slack droppers) shared with
            this one; empty for a single pantograph.
    """

    time: Array
    position: Array
    contact_force: Array
    head: Array
    wire_at_contact: Array
    support_x: Array
    support_uplift: Array
    slack_droppers: NDArray[np.int64]
    slack_changes: int
    steps: int
    diverged_at: float | None = None
    command: Array | None = None
    delivered: Array | None = None
    states: Array | None = None
    rho: Array | None = None
    bias: Array | None = None
    omega: Array | None = None
    actuator_limited: NDArray[np.bool_] | None = None
    controller_states: Array | None = None
    trailing: tuple[RunResult, ...] = ()

    @classmethod
    def from_core(cls, raw: Mapping[str, Any]) -> RunResult:
        """Wraps the dict of arrays ``_core.fe_simulate`` returns (each trailing pantograph's
        channels in its ``trailing`` list, the catenary's shared)."""
        f: dict[str, Any] = {k: np.asarray(raw[k], dtype=np.float64) for k in (
            "time", "position", "contact_force", "head", "wire_at_contact", "support_x")}
        uplift = np.asarray(raw["support_uplift"], dtype=np.float64).reshape(
            f["time"].shape[0], f["support_x"].shape[0])
        f.update(_firmware_channels(raw))
        # An active pantograph's command and delivered force (NaN for the others).
        f.update({k: np.asarray(raw[k], dtype=np.float64) for k in ("command", "delivered")
                  if k in raw and np.isfinite(np.asarray(raw[k], dtype=np.float64)).any()})
        trailing = tuple(cls.from_core({**raw, **t, "trailing": ()})
                         for t in raw.get("trailing", ()))
        return cls(**f, support_uplift=uplift, trailing=trailing,
                   slack_droppers=np.asarray(raw["slack_droppers"], dtype=np.int64),
                   slack_changes=int(raw["slack_changes"]), steps=int(raw["steps"]),
                   diverged_at=None if raw.get("diverged_at") is None
                   else float(raw["diverged_at"]))

    #: Deprecated name of the delivered force.
    applied = renamed("delivered")
    #: Deprecated: the count of slack-set changes, once each a refactorisation.
    refactorisations = renamed("slack_changes")

    def __len__(self) -> int:
        return int(self.time.shape[0])

    @property
    def sample_time(self) -> float:
        """Time between records [s]."""
        if len(self) < 2:
            raise InputError("time", self.time.tolist(), "a run needs at least two records to "
                             "have a sample time")
        return float(self.time[1] - self.time[0])

    def metrics(self, t_from: float = 0.0, t_to: float | None = None, *, reference: float,
                filtered: bool = False) -> Metrics:
        """The same ``Metrics`` as a lumped run's, over t_from <= t <= t_to [s] (t_to: the end
        of the passage), against `reference` [N] (rms error, iae).

        The contact force is the penalty force (0 where contact is lost, so the loss of
        contact counts those samples); with `filtered`, mean, std, min, max and mean +/- 3 std
        are those of its 20 Hz low-pass (causal, over the whole passage). The control effort is
        the active pantograph's command and delivered force; NaN for a passive chain or a
        moving force, which have none."""
        from ..model.results import Metrics  # noqa: F811 (at run time, here: fe loads light)

        start, end = check.window(t_from, float(self.time[-1]) if t_to is None else t_to,
                                  t_end=float(self.time[-1]), run="the passage")
        if not isinstance(filtered, bool):
            raise InputError("filtered", filtered, f"filtered must be a bool, got {filtered!r}")
        force = (_core.low_pass(self.contact_force, self.sample_time) if filtered
                 else self.contact_force)
        stats = _core.metrics(self.time, force, self.contact_force,
                              check.finite("reference", reference), start, end)
        effort: Mapping[str, float]
        if self.command is None or self.delivered is None:
            effort = dict.fromkeys(("u_rms", "u_peak", "delivered_rms", "delivered_peak",
                                    "limited_pct"), float("nan"))
        else:
            limited = (np.zeros(len(self), dtype=np.bool_) if self.actuator_limited is None
                       else self.actuator_limited)
            # A TypedDict of floats is a Mapping[str, object] to mypy.
            effort = cast(Mapping[str, float], _core.effort(
                self.time, self.command, self.delivered, limited, start, end))
        return Metrics(t_from=start, t_to=end, **stats, **effort)


@dataclass(frozen=True, eq=False)
class Elasticity:
    """Static uplift of the contact wire under an upward point force, along one span.

    Attributes:
        position: where the force pushes [m].
        uplift: the contact wire's static uplift there [m].
        force: the force [N].
        span: the span (0-based: between supports ``span`` and ``span + 1``).
    """

    position: Array
    uplift: Array
    force: float
    span: int

    @property
    def elasticity(self) -> Array:
        """Uplift per force [m/N]."""
        return self.uplift / self.force

    @property
    def uniformity(self) -> float:
        """The span's non-uniformity (e_max - e_min) / (e_max + e_min) [%], the figure
        catenary designers quote."""
        e = self.elasticity
        return float(100.0 * (e.max() - e.min()) / (e.max() + e.min()))

    def summary(self, catenary: Data) -> str:
        """One line: the elasticity at the span's first support and at its mid-span [mm/N],
        and the non-uniformity."""
        a, b = float(self.position[0]), float(self.position[-1])
        at = elasticity(catenary, [a, 0.5 * (a + b)], 1.0)
        return (f"static elasticity of span {self.span + 1} ({a:g}-{b:g} m): "
                f"{1e3 * at[0]:.3f} mm/N at the support, {1e3 * at[1]:.3f} mm/N at mid-span, "
                f"non-uniformity {self.uniformity:.0f} %")


def static(catenary: Data) -> StaticResult:
    """The catenary at rest (``_core.fe_static``)."""
    with blaming(catenary):
        raw = _core_function("fe_static")(_spec(catenary))
    return StaticResult(**{k: np.asarray(raw[k], dtype=np.float64) for k in (
        "x", "contact_wire", "messenger", "dropper_x", "dropper_length", "dropper_tension",
        "support_x")})


def elasticity(catenary: Data, positions: ArrayLike, force: float) -> Array:
    """Static uplift [m] of the contact wire under an upward point `force` [N] at each of
    `positions` [m from the first support] (``_core.fe_elasticity``)."""
    where = np.asarray(positions, dtype=np.float64).ravel().tolist()
    with blaming(catenary):
        out = _core_function("fe_elasticity")(_spec(catenary), where, plain(force))
    return np.asarray(out, dtype=np.float64)


def span_elasticity(catenary: Data, force: float, span: int | None = None,
                    points: int = 56) -> Elasticity:
    """The elasticity at `points` evenly spaced positions along one span, both supports
    included; `span` defaults to ``n_spans // 2``, the middle span (for an even count the
    second of the two middle ones)."""
    n = check.integer("points", points, 2)
    supports = static(catenary).support_x
    n_spans = supports.shape[0] - 1
    k = n_spans // 2 if span is None else check.integer("span", span, 0, n_spans - 1)
    x = np.linspace(supports[k], supports[k + 1], n)
    return Elasticity(x, elasticity(catenary, x, force), float(force), k)


def simulate(catenary: Data, pantograph: Data, run: Data) -> RunResult:
    """A pantograph's passage along the catenary (``_core.fe_simulate``); `run` holds speed
    [m/s], dt [s], contact_stiffness [N/m], start [m], distance [m] and record_every."""
    with blaming(catenary, pantograph, run):
        raw = _core_function("fe_simulate")(_spec(catenary), _spec(pantograph), _spec(run))
    res = RunResult.from_core(raw)
    if res.diverged_at is not None:
        from ..model.simulate import DivergenceWarning

        warnings.warn(f"the FE run diverged at t = {res.diverged_at:.6g} s (state not finite); "
                      "the record stops there", DivergenceWarning, stacklevel=2)
    return res


def simulate_pack(catenary: Data, passages: Sequence[tuple[Data, Data]], *,
                  lanes: int | None = None, workers: int = 0) -> list[RunResult]:
    """Several passages over one catenary at once (``_core.fe_simulate_pack``): each
    (pantograph, run) pair of `passages` as ``simulate`` runs it, `lanes` of them side by side
    in one substitution chain of the all-taut factor (1, 2, 4 or 8; None: ``pack_width``),
    each group of `lanes` on one of `workers` threads (0: one per core). Every run must take
    the same dt [s]; speeds, starts, distances, pantographs, controllers and seeds may differ.
    A passage's results do not depend on its pack-mates, on `lanes`, on `workers` or on its
    place; errors name it as ``passages[i]``."""
    pairs = _pairs(passages)
    with blaming(catenary):
        raws = _core_function("fe_simulate_pack")(_spec(catenary), pairs, lanes, workers)
    results = [RunResult.from_core(raw) for raw in raws]
    for i, res in enumerate(results):
        if res.diverged_at is not None:
            from ..model.simulate import DivergenceWarning

            warnings.warn(f"FE passage {i} diverged at t = {res.diverged_at:.6g} s (state not "
                          "finite); its record stops there", DivergenceWarning, stacklevel=2)
    return results


@dataclass(frozen=True, eq=False)
class PassageStatistics:
    """A passage's EN 50318 figures over stretches, taken while it ran (``pack_statistics``).

    Attributes:
        stretches: one ``en50318.Statistics`` a stretch, in their order (``uplift_mm`` NaN
            when no support lies in the stretch).
        steps: time steps taken.
        slack_changes: steps whose set of slack droppers changed.
        diverged_at: time of the first step whose state was not finite [s], or None (the
            figures are those of the records before it).
    """

    stretches: list[Statistics]
    steps: int
    slack_changes: int
    diverged_at: float | None


def _pairs(passages: Sequence[tuple[Data, Data]]) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    pairs = []
    for i, passage in enumerate(passages):
        pantograph, run = check.pair(f"passages[{i}]", passage, "a (pantograph, run) pair")
        pairs.append((_spec(pantograph), _spec(run)))
    return pairs


def _stretch_lists(stretches: Sequence[Any], n: int) -> tuple[list[list[tuple[float, float]]],
                                                                  bool]:
    """Each passage's stretches, and whether they were given once for all: a sequence of
    (from, to) pairs is every passage's, a sequence of such sequences one per passage."""
    items = list(stretches)
    shared = not items or not isinstance(items[0], (list, tuple)) or not items[0] or \
        not isinstance(items[0][0], (list, tuple))
    lists = [items] * n if shared else items
    out = []
    for k, pairs in enumerate(lists):
        where = "stretches" if shared else f"stretches[{k}]"
        row = []
        for j, pair in enumerate(pairs):
            x_from, x_to = check.pair(f"{where}[{j}]", pair, "a (from, to) pair [m]")
            row.append((float(x_from), float(x_to)))
        out.append(row)
    return out, shared


def pack_statistics(catenary: Data, passages: Sequence[tuple[Data, Data]],
                    stretches: Sequence[Any], *, lanes: int | None = None,
                    workers: int = 0) -> list[PassageStatistics]:
    """Each passage's EN 50318 figures over `stretches` [(from, to) m from the first support,
    both ends included; one list for every passage, or a list per passage], taken while it
    runs, so no trace is kept and memory stays that of the passages' state however long they
    run (``_core.fe_pack_statistics``). The same figures as ``en50318.statistics`` of the
    recorded passage (to rounding: the std by a running update); passages, `lanes` and
    `workers` as ``simulate_pack``."""
    from .en50318 import Statistics

    pairs = _pairs(passages)
    spans, shared = _stretch_lists(stretches, len(pairs))
    with blaming(catenary):
        try:
            raws = _core_function("fe_pack_statistics")(_spec(catenary), pairs, spans, lanes,
                                                        workers)
        except InputError as err:
            # Stretches given once for all: name them as given, not as passage i's copy.
            head, dot, rest = err.field.partition(".")
            if shared and dot and head.startswith("passages[") and rest.startswith("stretches"):
                raise InputError(rest, err.value, str(err).replace(err.field, rest)) from None
            raise
    out = []
    for i, raw in enumerate(raws):
        rows = [Statistics(mean=r["mean"], std=r["std"], stat_max=r["stat_max"],
                           stat_min=r["stat_min"], max=r["max"], min=r["min"],
                           uplift_mm=1e3 * r["uplift"],
                           loss_of_contact_pct=r["loss_of_contact_pct"],
                           samples=int(r["samples"]), stretch=stretch)
                for r, stretch in zip(raw["stretches"], spans[i], strict=True)]
        diverged = raw["diverged_at"]
        if diverged is not None:
            from ..model.simulate import DivergenceWarning

            warnings.warn(f"FE passage {i} diverged at t = {diverged:.6g} s (state not "
                          "finite); its figures are those of the records before",
                          DivergenceWarning, stacklevel=2)
        out.append(PassageStatistics(rows, int(raw["steps"]), int(raw["slack_changes"]),
                                     None if diverged is None else float(diverged)))
    return out


def pack_width(count: int) -> int:
    """The lanes ``simulate_pack`` takes for `count` passages on this CPU when not told (the
    core's choice: 2 on AVX2, 4 with AVX-512, at most `count`)."""
    return int(_core_function("fe_pack_width")(count))


def scenario_pantograph(scenario: Any) -> dict[str, Any]:
    """The pantograph of a `scenario` (``pantors.Scenario``) for the FE catenary
    (``Scenario.fe_pantograph_spec``): its passive one if it has one, else the paper's
    pantograph of its params (m1, b1, k1, m2, b2; the lumped catenary's kc, bc and the deltas
    are the FE model's business), controller, fault, noise, reference and actuator, as the
    core's "paper" kind. The lumped run's x0, dt and t_end do not apply: the FE run starts
    pressing with the reference force and has its own step and length."""
    return scenario.fe_pantograph_spec()


def simulate_scenario(catenary: Data, scenario: Any, run: Data) -> RunResult:
    """The pantograph, controller, fault and noise of `scenario` (``pantors.Scenario``) on the
    FE catenary: the controller runs as firmware at the FE step (``run["dt"]``), reading the
    pantograph's heights [m] and speeds [m/s] in the catenary's frame and chi, the integral of
    y_r - C x (C x the head-suspension force, as it was designed), and its command is held over
    the step. A limited actuator (``scenario.actuator``) saturates, rate-limits and lags the
    demand rho u + f as in the lumped loop, its anti-windup holding chi and the controller's
    states over a step that starts limited. The run starts pressing with the reference force."""
    return simulate(catenary, scenario_pantograph(scenario), run)
