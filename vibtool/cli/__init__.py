"""The ``vibtool`` command: parse options, call the library, format its results."""

from .app import main

__all__ = ["main"]
