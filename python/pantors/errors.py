"""The package's exceptions. ``InputError`` is raised by the Rust core's checks (through the
binding) and by the few Python-only checks (``_checks``), so callers match the field, not the
wording of the message."""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator
from typing import Any


class InputError(ValueError):
    """An input was refused.

    Attributes:
        field: dotted path of the refused field as the user spells it, e.g. ``params.m1``,
            ``fault.rho_values[2]`` or ``controller.gains.Gamma``.
        value: the refused value (the object given, or the number the core saw).
    """

    def __init__(self, field: str, value: object, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.value = value

    def __reduce__(self) -> tuple[type[InputError], tuple[str, object, str]]:
        # Exceptions pickle through their args; keep field and value across processes.
        return (type(self), (self.field, self.value, str(self)))


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C during ``simulate_batch``: a KeyboardInterrupt that keeps what had finished.

    Attributes:
        results: one entry per scenario, in input order: its ``SimResult`` if the run finished
            before the interrupt, else None.
    """

    def __init__(self, results: list[Any]) -> None:
        done = sum(r is not None for r in results)
        super().__init__(f"batch interrupted: {done} of {len(results)} scenarios had finished "
                         "(their results are in .results)")
        self.results = results


class PlausibilityWarning(UserWarning):
    """A value a pantograph can have but hardly ever does, usually a slip of unit; the message
    names the likely slip (the rules are the core's, ``panto_core::plausible``).

    Attributes:
        field: dotted path of the field.
        value: the value given.
    """

    def __init__(self, field: str, value: float, message: str) -> None:
        super().__init__(message)
        self.field = field
        self.value = value


def user_stacklevel() -> int:
    """The ``stacklevel`` that points a warning issued by this function's caller at the user's
    line: the first frame outside pantors and the machinery it runs through (``contextlib``,
    ``dataclasses.replace`` and the generated ``__init__``, which runs in the globals of the
    class's module)."""
    import sys

    frame = sys._getframe(1)
    level = 1
    while frame is not None and _internal(frame.f_globals.get("__name__", "")):
        frame, level = frame.f_back, level + 1  # type: ignore[assignment]
    return level


def deprecated(old: str, new: str) -> None:
    """Warns, at the user's line, that `old` is deprecated for `new` (an old name is kept for
    one release)."""
    import warnings

    warnings.warn(f"{old} is deprecated; use {new} (the old name goes in the next release)",
                  DeprecationWarning, stacklevel=user_stacklevel())


class renamed:  # noqa: N801 (a descriptor, used like a property)
    """A deprecated attribute that reads its new name (``u_applied = renamed("delivered")``),
    with a DeprecationWarning naming it."""

    def __init__(self, new: str) -> None:
        self.new = new

    def __set_name__(self, owner: type, name: str) -> None:
        self.old, self.owner = name, owner.__name__

    def __get__(self, obj: Any, objtype: Any = None) -> Any:
        if obj is None:
            return self
        deprecated(f"{self.owner}.{self.old}", f"{self.owner}.{self.new}")
        return getattr(obj, self.new)


def _internal(module: str) -> bool:
    return module in ("pantors", "dataclasses", "contextlib") or module.startswith("pantors.")


class _Findings:
    """The plausibility findings of a batch: per (field, kind of slip), the scenarios that had
    one and the first finding as the example."""

    def __init__(self) -> None:
        self.scenarios = 0
        self.current: list[tuple[str, float, str]] = []
        self.kinds: dict[tuple[str, str], tuple[int, tuple[str, float, str]]] = {}

    def add(self, findings: list[tuple[str, float, str]]) -> None:
        self.current.extend(findings)

    def next_scenario(self) -> None:
        """The findings added since the last call belong to one more scenario."""
        self.scenarios += 1
        seen = set()
        for finding in self.current:
            key = (finding[0], _slip(finding[2]))
            if key in seen:
                continue
            seen.add(key)
            count, example = self.kinds.get(key, (0, finding))
            self.kinds[key] = (count + 1, example)
        self.current = []


def _slip(message: str) -> str:
    """The kind of slip a core message names: its text after "is outside the usual lo..hi: ",
    with the numbers taken out (they are the value's)."""
    import re

    return re.sub(r"[-+]?\d[\d.e+-]*", "#", message.partition(": ")[2])


#: The findings of the batch running now in this thread, if any (``batch_warnings``).
_batch: contextvars.ContextVar[_Findings | None] = contextvars.ContextVar("pantors_batch",
                                                                          default=None)


def warn_implausible(findings: list[tuple[str, float, str]]) -> None:
    """Issues one PlausibilityWarning per (field, value, message) the core found, pointed at the
    user's line; inside ``batch_warnings`` they are kept for its summary."""
    import warnings

    if not findings:
        return
    batch = _batch.get()
    if batch is not None:
        batch.add(findings)
        return
    level = user_stacklevel()
    for field, value, message in findings:
        warnings.warn(PlausibilityWarning(field, value, message), stacklevel=level)


@contextlib.contextmanager
def batch_warnings() -> Iterator[_Findings]:
    """Inside, plausibility findings are gathered (call ``.next_scenario()`` after each scenario
    is built); on leaving, one PlausibilityWarning per field and kind of slip says how many
    scenarios had it, the slip, and the first scenario's value, pointed at the user's line. A
    batch nested in another reports to the outer one."""
    import warnings

    outer = _batch.get()
    if outer is not None:
        yield outer
        return
    found = _Findings()
    token = _batch.set(found)
    try:
        yield found
    finally:
        _batch.reset(token)
    level = user_stacklevel()
    for (field, _), (count, (_, value, message)) in found.kinds.items():
        warnings.warn(PlausibilityWarning(
            field, value, f"{count} of {found.scenarios} scenarios: {field} is implausible, "
            f"e.g. {message}"), stacklevel=level)


def require(module: str, extra: str, what: str) -> Any:
    """Imports an optional dependency, or raises ImportError saying which extra brings it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise ImportError(f"{what} needs {module}: pip install 'pantors[{extra}]'") from err
