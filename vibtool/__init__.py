"""vibtool: find and suppress vibrations in physical human-robot interaction.

The time-domain vibration observer and controller of Lecours, Otis, Belzile
and Gosselin (Mechatronics, 2016) as a library and a command-line tool.
"""

from .config import PRESETS, ObserverConfig, load_config, preset
from .errors import ConfigError, DataError, InputError, VibtoolError, VibtoolWarning
from .observer import ObserverResult, control_ratio, observe
from .windows import WindowSizes, sample_period, window_sizes

__version__ = "0.1.0"

_LAZY = {"StreamChunk": "streaming", "StreamingObserver": "streaming"}


def __getattr__(name: str):
    # the streaming module loads numba; keep `import vibtool` (and --help) fast
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "PRESETS",
    "ConfigError",
    "DataError",
    "InputError",
    "ObserverConfig",
    "ObserverResult",
    "StreamChunk",
    "StreamingObserver",
    "VibtoolError",
    "VibtoolWarning",
    "WindowSizes",
    "control_ratio",
    "load_config",
    "observe",
    "preset",
    "sample_period",
    "window_sizes",
]
