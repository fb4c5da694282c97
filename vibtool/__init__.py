"""vibtool: find and suppress vibrations in physical human-robot interaction.

The time-domain vibration observer and controller of Lecours, Otis, Belzile
and Gosselin (Mechatronics, 2016) as a library and a command-line tool.

Everything the ``vibtool`` command does is a call here: :func:`observe` and
:class:`StreamingObserver` (the observer), :func:`read_signal` and
:func:`inventory` (logs), :func:`tune_bands` and :func:`tune_from_log`
(tuning), :func:`simulate` (closed-loop checks), :func:`passivity_observer`,
:func:`spectral_observer` and :func:`compare_log` (the baselines). The
subpackages hold the parts of the method; see docs/architecture.md.
"""

from typing import TYPE_CHECKING

from ._version import __version__ as __version__
from .errors import ConfigError, DataError, InputError, VibtoolError, VibtoolWarning
from .observer.config import PRESETS, ObserverConfig, load_config, preset

if TYPE_CHECKING:  # what the lazy table below gives at run time, for type checkers
    from .baselines.compare import CompareReport, compare_log, compare_scenarios
    from .baselines.passivity import PassivityResult, passivity_observer
    from .baselines.spectral import SpectralConfig, SpectralResult, spectral_observer
    from .observer.offline import control_ratio, observe
    from .observer.streaming import StreamingObserver
    from .observer.summary import Summary
    from .observer.timeline import ObserverResult, StreamChunk
    from .observer.windows import WindowSizes, sample_period, window_sizes
    from .outputs.result import Result
    from .readers import read_signal
    from .readers.contents import LogInventory
    from .readers.inventory import inventory
    from .series.request import Signal, SignalRequest
    from .series.segments import Segment
    from .simulation.engine import simulate
    from .simulation.report import SimulationReport
    from .simulation.request import SimulationRequest
    from .tuning.fromlog import tune_from_log
    from .tuning.result import LogSurvey, LogTuning
    from .tuning.table1 import Tuning, tune_bands

# numpy, numba, pandas and the log libraries load on first use, so that
# `import vibtool` and `vibtool --help` stay fast
_LAZY = {
    "compare_log": "baselines.compare",
    "compare_scenarios": "baselines.compare",
    "PassivityResult": "baselines.passivity",
    "passivity_observer": "baselines.passivity",
    "CompareReport": "baselines.compare",
    "SpectralConfig": "baselines.spectral",
    "SpectralResult": "baselines.spectral",
    "spectral_observer": "baselines.spectral",
    "control_ratio": "observer.offline",
    "observe": "observer.offline",
    "StreamingObserver": "observer.streaming",
    "Summary": "observer.summary",
    "ObserverResult": "observer.timeline",
    "StreamChunk": "observer.timeline",
    "WindowSizes": "observer.windows",
    "sample_period": "observer.windows",
    "window_sizes": "observer.windows",
    "Result": "outputs.result",
    "read_signal": "readers",
    "LogInventory": "readers.contents",
    "inventory": "readers.inventory",
    "Signal": "series.request",
    "SignalRequest": "series.request",
    "Segment": "series.segments",
    "simulate": "simulation.engine",
    "SimulationReport": "simulation.report",
    "SimulationRequest": "simulation.request",
    "tune_from_log": "tuning.fromlog",
    "LogSurvey": "tuning.result",
    "LogTuning": "tuning.result",
    "Tuning": "tuning.table1",
    "tune_bands": "tuning.table1",
}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "CompareReport",
    "ConfigError",
    "DataError",
    "InputError",
    "LogInventory",
    "LogSurvey",
    "LogTuning",
    "ObserverConfig",
    "ObserverResult",
    "PRESETS",
    "PassivityResult",
    "Result",
    "Segment",
    "Signal",
    "SignalRequest",
    "SimulationReport",
    "SimulationRequest",
    "SpectralConfig",
    "SpectralResult",
    "StreamChunk",
    "StreamingObserver",
    "Summary",
    "Tuning",
    "VibtoolError",
    "VibtoolWarning",
    "WindowSizes",
    "compare_log",
    "compare_scenarios",
    "control_ratio",
    "inventory",
    "load_config",
    "observe",
    "passivity_observer",
    "preset",
    "read_signal",
    "sample_period",
    "simulate",
    "spectral_observer",
    "tune_bands",
    "tune_from_log",
    "window_sizes",
]
