"""The package's exceptions. ``InputError`` is raised by the Rust core's checks (through the
binding) and by the few Python-only checks (``_checks``), so callers match the field, not the
wording of the message."""

from __future__ import annotations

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


def warn_implausible(findings: list[tuple[str, float, str]], stacklevel: int = 3) -> None:
    """Issues one PlausibilityWarning per (field, value, message) the core found."""
    import warnings

    for field, value, message in findings:
        warnings.warn(PlausibilityWarning(field, value, message), stacklevel=stacklevel)


def require(module: str, extra: str, what: str) -> Any:
    """Imports an optional dependency, or raises ImportError saying which extra brings it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise ImportError(f"{what} needs {module}: pip install 'pantors[{extra}]'") from err
