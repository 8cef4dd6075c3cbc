"""The ``pantors`` command (``main``)."""

from .main import main

__all__ = ["main"]
