"""The package version, in a module of its own so the CLI can import it cheaply."""

__version__ = "0.1.0"
