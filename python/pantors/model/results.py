"""Simulation results as numpy arrays, their metrics, and exports to pandas and python-control."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import _checks as check
from .. import _core
from .._schema import EffortFields, MetricsFields
from .._spec import SimResultSpec
from ..errors import InputError, renamed, require
from .plant import AUGMENTED_STATE_NAMES
from .sampling import FirmwareRecord

if TYPE_CHECKING:
    from ..fe.solve import RunResult
    from .scenario import Scenario

Array = NDArray[np.float64]


def _firmware(raw: SimResultSpec) -> FirmwareRecord | None:
    """A sampled run's firmware record, if it has one."""
    fw = raw.get("firmware")
    if fw is None:
        return None
    return FirmwareRecord(time=fw["time"], readings=fw["readings"], hold=fw["hold"],
                          chi=fw["chi"], command=fw["command"])


@dataclass(frozen=True)
class Metrics(EffortFields, MetricsFields):
    """Contact-force statistics and control effort over a window (EN 50367 / EN 50318 style).
    The fields are the core's (``panto_core::metrics``: Metrics, then Effort), then the window.

    Attributes:
        t_from, t_to: the window [s].
    """

    t_from: float
    t_to: float

    #: Deprecated names of the delivered force's RMS and peak.
    applied_rms = renamed("delivered_rms")
    applied_peak = renamed("delivered_peak")

    def as_dict(self) -> dict[str, float]:
        """The fields as a plain dict."""
        return dict(self.__dict__)

    def __repr__(self) -> str:
        return (f"Metrics({self.t_from:.4g}-{self.t_to:.4g} s, {self.samples} samples: "
                f"F_c mean {self.mean:.4g} N, std {self.std:.4g} N, min {self.min:.4g} N, "
                f"max {self.max:.4g} N, mean-3std {self.stat_min:.4g} N, "
                f"mean+3std {self.stat_max:.4g} N, loss of contact "
                f"{self.loss_of_contact_pct:.3g} %, rms error {self.rms_error:.4g} N, "
                f"iae {self.iae:.4g} N s; u rms {self.u_rms:.4g} N, peak {self.u_peak:.4g} N; "
                f"delivered rms {self.delivered_rms:.4g} N, peak {self.delivered_peak:.4g} N, "
                f"actuator limited {self.limited_pct:.3g} %)")


@dataclass(frozen=True, eq=False)
class SimResult:
    """One run, recorded every ``scenario.record_every`` steps (N samples).

    Attributes:
        time: sample times [s], (N,).
        states: xbar = [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)], (N, 5).
        contact_force: max(C x, 0) [N], (N,).
        contact_force_raw: C x [N] (negative = contact would be lost), (N,).
        u: commanded uplift [N], (N,); with a sampled controller, the command the actuator
            holds at each sample (after the delay).
        delivered: force the actuator delivers [N], (N,): rho u + f, after the scenario's
            ``Actuator`` limits if it has one.
        actuator_limited: a limit of the actuator (saturation or rate) binds, (N,) bool.
        rho: loss of effectiveness, (N,).
        bias: bias fault f [N], (N,).
        omega: held aerodynamic forces [omega_1 (frame), omega_2 (head)] [N], (N, 2).
        k1_hat, k4_hat, k5_hat: the adaptive estimates (for another controller its own
            states, zeros past them: ``controller_states``).
        firmware: a sampled controller's every sample (``FirmwareRecord``: what it read and
            commanded), or None when the controller ran continuously. With sampling,
            ``states`` holds the plant's chi (the exact integral of y_r - C x) and
            ``k1_hat`` ... the firmware's estimates.
        diverged: the run stopped early because the state left its bounds or became non-finite.
        diverged_at: time of that step [s], or None.
        scenario: the scenario that was run.
        passage: on an FE catenary, the passage's own channels (``pantors.fe.RunResult``:
            position, head, wire at the contact, support uplift, slack droppers, ...); None on
            the lumped one. There ``contact_force`` and ``contact_force_raw`` are both the
            penalty force (0 where contact is lost), ``states`` the firmware's xbar in the
            catenary's frame; a passive pantograph (``Scenario.pantograph``) has no firmware,
            so its xbar is NaN but for x1 (the head), its u and delivered force NaN, rho 1 and
            its bias, noise and estimates 0.
    """

    time: Array
    states: Array
    contact_force: Array
    contact_force_raw: Array
    u: Array
    delivered: Array
    actuator_limited: NDArray[np.bool_]
    rho: Array
    bias: Array
    omega: Array
    k1_hat: Array
    k4_hat: Array
    k5_hat: Array
    diverged: bool
    diverged_at: float | None
    scenario: Scenario
    firmware: FirmwareRecord | None = None
    passage: RunResult | None = None

    #: Deprecated name of the delivered force.
    u_applied = renamed("delivered")

    @classmethod
    def from_core(cls, raw: SimResultSpec, scenario: Scenario) -> SimResult:
        """Wraps the dict of arrays the Rust core returns."""
        ctrl = np.asarray(raw["controller_states"])
        return cls(
            time=raw["time"], states=raw["states"], contact_force=raw["contact_force"],
            contact_force_raw=raw["contact_force_raw"], u=raw["u"], delivered=raw["delivered"],
            actuator_limited=raw["actuator_limited"],
            rho=raw["rho"], bias=raw["bias"], omega=raw["omega"], k1_hat=ctrl[:, :5],
            k4_hat=ctrl[:, 5], k5_hat=ctrl[:, 6], diverged=raw["diverged_at"] is not None,
            diverged_at=raw["diverged_at"], scenario=scenario,
            firmware=_firmware(raw))

    @classmethod
    def from_passage(cls, run: RunResult, scenario: Scenario) -> SimResult:
        """A passage over an FE catenary (``pantors.fe.RunResult``) as the one result type:
        the firmware's channels where the pantograph has them, the passage kept whole."""
        n = len(run)
        nan = np.full(n, np.nan)
        states = run.states
        if states is None:  # a passive pantograph: no firmware, only the head is known
            states = np.full((n, 5), np.nan)
            states[:, 3] = run.head
        ctrl = (np.zeros((n, 7)) if run.controller_states is None
                else np.asarray(run.controller_states))
        return cls(
            time=run.time, states=states, contact_force=run.contact_force,
            contact_force_raw=run.contact_force,
            u=nan if run.command is None else run.command,
            delivered=nan if run.delivered is None else run.delivered,
            actuator_limited=(np.zeros(n, dtype=np.bool_) if run.actuator_limited is None
                              else run.actuator_limited),
            rho=np.ones(n) if run.rho is None else run.rho,
            bias=np.zeros(n) if run.bias is None else run.bias,
            omega=np.zeros((n, 2)) if run.omega is None else run.omega,
            k1_hat=ctrl[:, :5], k4_hat=ctrl[:, 5], k5_hat=ctrl[:, 6],
            diverged=run.diverged_at is not None, diverged_at=run.diverged_at,
            scenario=scenario, passage=run)

    def __len__(self) -> int:
        return int(self.time.shape[0])

    @property
    def trailing(self) -> tuple[SimResult, ...]:
        """Each trailing pantograph's run (``Scenario.trailing``), nearest first, as this
        result type (its passage the trailing pantograph's); empty for one pantograph or the
        lumped catenary."""
        if self.passage is None:
            return ()
        return tuple(SimResult.from_passage(t, self.scenario) for t in self.passage.trailing)

    @property
    def controller_states(self) -> Array:
        """The controller's own states, (N, 7): the adaptive FTC's [K1hat, k4hat, k5hat], a
        SpanFeedforward's [a_0, b_0, a_1, b_1, a_2, b_2, 0] [N]; zeros for the others."""
        return np.column_stack([self.k1_hat, self.k4_hat, self.k5_hat])

    @property
    def x1(self) -> Array:
        """Head displacement [m]."""
        return self.states[:, 3]

    @property
    def x2(self) -> Array:
        """Frame displacement [m]."""
        return self.states[:, 4]

    @property
    def chi(self) -> Array:
        """Integral of the tracking error [N s]."""
        return self.states[:, 0]

    @property
    def error(self) -> Array:
        """Tracking error y_r - F_c [N]."""
        return self.scenario.reference - self.contact_force

    @property
    def contact_force_filtered(self) -> Array:
        """The contact force through the standards' 20 Hz low-pass (the core's 4th-order
        Butterworth, causal, started at the first sample's value) [N], (N,)."""
        sc = self.scenario
        interval = float(self.time[1] - self.time[0]) if len(self) > 1 else sc.dt
        try:
            return _core.low_pass(self.contact_force, interval)
        except InputError as err:
            if err.field != "sample_time":
                raise
            # The core's rule (the cut-off below the Nyquist frequency), in the user's fields.
            limit = 0.5 / _core.CONTACT_FORCE_CUTOFF_HZ
            raise InputError("record_every", sc.record_every, (
                f"the {_core.CONTACT_FORCE_CUTOFF_HZ:g} Hz filter of the contact force needs "
                f"samples less than {limit:g} s apart, but dt * record_every = "
                f"{sc.dt:g} s * {sc.record_every} = {sc.dt * sc.record_every:g} s: lower "
                "record_every or dt"
            )) from None

    def metrics(self, t_from: float = 0.0, t_to: float | None = None, *,
                filtered: bool = False) -> Metrics:
        """Contact-force statistics over t_from <= t <= t_to [s] (t_to: the end of the run).

        With `filtered`, mean, std, min, max and mean +/- 3 std are those of the 20 Hz
        low-passed force (``contact_force_filtered``), as EN 50317 / EN 50318 evaluate it; the
        loss of contact stays that of the raw C x. The filter runs over the whole run, so the
        window sees no start-up transient of its own. On an FE catenary these are the
        passage's (``RunResult.metrics``), the effort NaN for a passive pantograph."""
        if self.passage is not None:
            return self.passage.metrics(t_from, t_to, reference=self.scenario.reference,
                                        filtered=filtered)
        start, end = check.window(t_from, float(self.time[-1]) if t_to is None else t_to,
                                  t_end=self.scenario.t_end)
        if not isinstance(filtered, bool):
            raise InputError("filtered", filtered, f"filtered must be a bool, got {filtered!r}")
        force_values = self.contact_force_filtered if filtered else self.contact_force
        force = _core.metrics(self.time, force_values, self.contact_force_raw,
                              self.scenario.reference, start, end)
        effort = _core.effort(self.time, self.u, self.delivered, self.actuator_limited, start,
                              end)
        return Metrics(t_from=start, t_to=end, **force, **effort)

    def assess_en50367(self, t_from: float = 0.0, t_to: float | None = None) -> Any:
        """The window's 20 Hz filtered contact force against EN 50367's criteria for AC lines
        (``pantors.reports.en50367.assess``): pass or fail per line."""
        from ..reports.en50367 import assess

        return assess(self.metrics(t_from, t_to, filtered=True), 3.6 * self.scenario.params.speed)

    def span_mean(self) -> tuple[Array, Array]:
        """The contact force averaged over one span passage L / v (trailing window), which
        removes the catenary's periodic ripple: (times [s], means [N]) for every sample with a
        full window behind it."""
        p = self.scenario.params
        cat = self.scenario.catenary
        span = p.span_length if cat is None else cat.span_length
        dt = float(self.time[1] - self.time[0]) if len(self) > 1 else 0.0
        n = int(round(span / p.speed / dt)) if dt > 0 and p.speed > 0 else 1
        n = max(1, min(n, len(self)))
        c = np.concatenate([[0.0], np.cumsum(self.contact_force)])
        return self.time[n - 1:], (c[n:] - c[:-n]) / n

    def recovery_time(self, band: float = 10.0, dwell: float | None = None) -> float | None:
        """Seconds from the fault (``scenario.fault.fault_time``) until the span-averaged
        contact force (``span_mean``, which removes the catenary's ripple) is back within
        reference +/- band [N].

        - ``dwell=None``: back for good, i.e. inside the band from then to the end of the run.
          One late excursion (noise) makes it None.
        - ``dwell`` [s]: back for at least `dwell` seconds without a break; robust to a late
          excursion, e.g. ``dwell = 5 * L / v``.

        0 if the force never leaves the band; None if there is no fault, the run diverged, or it
        is not back (for `dwell` s) before the run ends."""
        b = check.positive("band", band)
        d = None if dwell is None else check.positive("dwell", dwell)
        t_fault = self.scenario.fault.fault_time
        if t_fault is None or self.diverged:
            return None
        t, m = self.span_mean()
        after = t >= t_fault
        t, inside = t[after], np.abs(m[after] - self.scenario.reference) <= b
        if inside.all():
            return 0.0
        if d is None:
            last_out = int(np.flatnonzero(~inside)[-1])
            return None if last_out == inside.size - 1 else float(t[last_out + 1] - t_fault)
        # The first stretch inside the band that lasts `dwell` seconds.
        edges = np.diff(np.concatenate([[False], inside, [False]]).astype(np.int8))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
        for a, z in zip(starts, ends, strict=True):
            if t[z] - t[a] >= d:
                return float(t[a] - t_fault)
        return None

    def to_pandas(self) -> Any:
        """A pandas DataFrame indexed by time [s] (needs pandas)."""
        pd = require("pandas", "pandas", "SimResult.to_pandas")

        cols: dict[str, NDArray[Any]] = {
            n: self.states[:, i] for i, n in enumerate(AUGMENTED_STATE_NAMES)}
        cols.update(contact_force=self.contact_force, contact_force_raw=self.contact_force_raw,
                    u=self.u, delivered=self.delivered, actuator_limited=self.actuator_limited,
                    rho=self.rho, bias=self.bias,
                    omega1=self.omega[:, 0], omega2=self.omega[:, 1], k4_hat=self.k4_hat,
                    k5_hat=self.k5_hat)
        for i in range(5):
            cols[f"k1_hat_{i}"] = self.k1_hat[:, i]
        return pd.DataFrame(cols, index=pd.Index(self.time, name="time"))

    def to_control(self) -> Any:
        """A ``control.TimeResponseData`` with labelled states, inputs [u, delivered, omega1,
        omega2] and outputs [contact_force, contact_force_raw] (needs python-control)."""
        control = require("control", "control", "SimResult.to_control")

        inputs = np.vstack([self.u, self.delivered, self.omega[:, 0], self.omega[:, 1]])
        outputs = np.vstack([self.contact_force, self.contact_force_raw])
        return control.TimeResponseData(
            self.time, outputs, self.states.T, inputs,
            output_labels=["contact_force", "contact_force_raw"],
            state_labels=list(AUGMENTED_STATE_NAMES),
            input_labels=["u", "delivered", "omega1", "omega2"],
            title="pantors simulation", sysname="pantograph")
