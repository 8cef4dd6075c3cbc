"""What every record dataclass shares (the generated ``<Name>Fields`` of ``_schema.py`` extend
it): its spec for the core, its values stored as the core read them, ``replace``, and its
docstring's "Attributes:" entries from the core's field documentation."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar, Self


def _floats(v: Any) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


def _optional_float(v: Any) -> float | None:
    return None if v is None else float(v)


#: How a value is stored once the core has accepted it, by the annotation of its field (the
#: text of it: the record modules take ``from __future__ import annotations``).
_STORED: dict[str, Callable[[Any], Any]] = {
    "float": float, "bool": bool, "int": int, "float | None": _optional_float,
    "tuple[float, ...]": _floats,
}


def _field_kinds(record_class: type) -> dict[str, str]:
    """The annotation of each field a record class declares itself, by name, in order."""
    annotations = record_class.__dict__.get("__annotations__", {})
    kinds = {name: kind for name, kind in annotations.items()
             if not kind.startswith("ClassVar")}
    unknown = {name: kind for name, kind in kinds.items() if kind not in _STORED}
    if unknown:
        raise TypeError(f"{record_class.__name__}: no storage for the fields {unknown}")
    return kinds


def _entries(fields_class: type) -> str:
    """The "Attributes:" entries of a generated ``<Name>Fields`` docstring."""
    doc = fields_class.__doc__ or ""
    return doc.split("    Attributes:\n", 1)[-1].rstrip().removesuffix('"""').rstrip()


class Record:
    """A record of the core: fields named, typed and documented by the core's table."""

    __slots__ = ()
    #: The core's fields, by name, with their annotations: the fields a direct subclass
    #: declares (a subclass of that one adds only Python-only fields).
    _kinds: ClassVar[dict[str, str]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if Record in cls.__bases__:
            cls._kinds = _field_kinds(cls)
        # A subclass's own docstring gets the core's field entries under "Attributes:" (its
        # own entries, Python-only arguments, follow them), read off the generated bases.
        doc = cls.__dict__.get("__doc__")
        entries = "\n".join(_entries(base) for base in reversed(cls.__mro__[1:])
                            if base.__name__.endswith("Fields") and "_kinds" in base.__dict__)
        if doc and entries and entries not in doc:
            if "    Attributes:\n" in doc:
                doc = doc.replace("    Attributes:\n", "    Attributes:\n" + entries + "\n", 1)
            else:
                doc = doc.rstrip() + "\n\n    Attributes:\n" + entries + "\n    "
            cls.__doc__ = doc

    def _core_fields(self) -> dict[str, Any]:
        """The fields the core reads, by name (the record's spec)."""
        return {name: getattr(self, name) for name in self._kinds}

    def _store_as_read(self) -> None:
        """Stores each field as the core read it (ints as floats, sequences as tuples)."""
        for name, kind in self._kinds.items():
            object.__setattr__(self, name, _STORED[kind](getattr(self, name)))

    def replace(self, **changes: Any) -> Self:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]
