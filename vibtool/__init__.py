"""vibtool: find and suppress vibrations in physical human-robot interaction.

The time-domain vibration observer and controller of Lecours, Otis, Belzile
and Gosselin (Mechatronics, 2016) as a library and a command-line tool.
"""

from ._version import __version__ as __version__
from .errors import ConfigError, DataError, InputError, VibtoolError, VibtoolWarning
from .observer.config import PRESETS, ObserverConfig, load_config, preset

# numpy (observer, windows) and numba (streaming) load on first use, so that
# `import vibtool` and `vibtool --help` stay fast
_LAZY = {
    "ObserverResult": "observer.offline",
    "control_ratio": "observer.offline",
    "observe": "observer.offline",
    "StreamChunk": "observer.streaming",
    "StreamingObserver": "observer.streaming",
    "WindowSizes": "observer.windows",
    "sample_period": "observer.windows",
    "window_sizes": "observer.windows",
    "Signal": "series.timeseries",
    "SignalRequest": "series.timeseries",
    "read_signal": "readers",
    "tune_bands": "tuning.table1",
    "tune_from_log": "tuning.fromlog",
    "SimulationRequest": "simulation.run",
    "simulate": "simulation.run",
    "passivity_observer": "baselines.passivity",
    "SpectralConfig": "baselines.spectral",
    "spectral_observer": "baselines.spectral",
    "compare_log": "baselines.compare",
    "compare_scenarios": "baselines.compare",
}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "PRESETS",
    "Signal",
    "SignalRequest",
    "SimulationRequest",
    "SpectralConfig",
    "compare_log",
    "compare_scenarios",
    "passivity_observer",
    "read_signal",
    "simulate",
    "spectral_observer",
    "tune_bands",
    "tune_from_log",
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
