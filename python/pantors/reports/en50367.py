"""The contact force held against EN 50367's criteria for the interaction of pantograph and
overhead line on AC lines.

Source: EN 50367:2012, "Railway applications - Current collection systems - Technical criteria
for the interaction between pantograph and overhead line", clause 7 (the mean contact force
curve and the dynamic-behaviour criteria). We could not consult the standard here: the three
criteria below are as the public literature and this project's design notes quote them, and the
clause is cited without table numbers for that reason. The statistics are of the contact force
low-passed at 20 Hz (``SimResult.metrics(filtered=True)``), as EN 50317 / EN 50318 evaluate it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _checks as check
from ..model.results import Metrics

#: Where the criteria come from.
SOURCE = "EN 50367:2012, clause 7 (AC lines)"


def target_mean_force(speed_kmh: float) -> float:
    """The mean contact force EN 50367 sets for AC lines, Fm = 0.00097 v^2 + 70 [N], with the
    train speed v [km/h]."""
    v = check.non_negative("speed_kmh", speed_kmh)
    return 0.00097 * v * v + 70.0


@dataclass(frozen=True)
class Criterion:
    """One line of the assessment.

    Attributes:
        name: what is checked.
        value: the measured figure [N].
        limit: its bound [N].
        passed: whether the figure is within the bound.
        source: edition and clause of the criterion.
    """

    name: str
    value: float
    limit: float
    passed: bool
    source: str = SOURCE


@dataclass(frozen=True)
class Assessment:
    """The window's contact force against each criterion.

    Attributes:
        speed_kmh: the train speed [km/h].
        target_mean: Fm of EN 50367 at that speed [N].
        metrics: the 20 Hz filtered statistics assessed.
        criteria: pass or fail per line.
    """

    speed_kmh: float
    target_mean: float
    metrics: Metrics
    criteria: tuple[Criterion, ...]

    @property
    def passed(self) -> bool:
        """Every line passed."""
        return all(c.passed for c in self.criteria)

    def markdown(self) -> str:
        """The assessment as a markdown table."""
        lines = [f"EN 50367 assessment at {self.speed_kmh:.4g} km/h, window "
                 f"{self.metrics.t_from:.4g}-{self.metrics.t_to:.4g} s, contact force "
                 "low-passed at 20 Hz", "",
                 "| criterion | value [N] | limit [N] | result | source |", "|---|---|---|---|---|"]
        for c in self.criteria:
            lines.append(f"| {c.name} | {c.value:.4g} | {c.limit:.4g} | "
                         f"{'pass' if c.passed else 'FAIL'} | {c.source} |")
        return "\n".join(lines)


def assess(metrics: Metrics, speed_kmh: float) -> Assessment:
    """Holds 20 Hz filtered contact-force statistics against EN 50367 (AC lines):

    - the mean contact force does not exceed Fm = 0.00097 v^2 + 70 N;
    - its standard deviation sigma <= 0.3 Fm;
    - the statistical minimum Fm - 3 sigma > 0 (taken with the measured mean).
    """
    fm = target_mean_force(speed_kmh)
    criteria = (
        Criterion("mean contact force <= Fm = 0.00097 v^2 + 70", metrics.mean, fm,
                  metrics.mean <= fm),
        Criterion("standard deviation sigma <= 0.3 Fm", metrics.std, 0.3 * fm,
                  metrics.std <= 0.3 * fm),
        Criterion("statistical minimum mean - 3 sigma > 0", metrics.stat_min, 0.0,
                  metrics.stat_min > 0.0),
    )
    return Assessment(float(speed_kmh), fm, metrics, criteria)
