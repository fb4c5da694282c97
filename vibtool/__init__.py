"""vibtool: find and suppress vibrations in physical human-robot interaction, with the
time-domain vibration observer and controller of Lecours, Otis, Belzile and Gosselin
(Mechatronics, 2016), as a library and a command-line tool (docs/architecture.md)."""

# ruff: noqa: F401  (the TYPE_CHECKING imports are the exports, used at run time by name)
import functools
from typing import TYPE_CHECKING

from ._version import __version__ as __version__

# The public API, listed once: type checkers read these imports; at run time _exports()
# reads them off this block and each name loads on first use (numpy, numba, pandas and
# the log libraries with it), so that `import vibtool` and `vibtool --help` stay fast.
if TYPE_CHECKING:
    from .baselines.compare import CompareReport, compare_log, compare_scenarios
    from .baselines.passivity import PassivityResult, passivity_observer
    from .baselines.spectral import SpectralConfig, SpectralResult, spectral_observer
    from .errors import ConfigError, DataError, InputError, VibtoolError, VibtoolWarning
    from .observer.config import PRESETS, ObserverConfig, load_config, preset
    from .observer.offline import observe
    from .observer.streaming import StreamingObserver
    from .observer.summary import Summary
    from .observer.timeline import ObserverResult, StreamChunk
    from .observer.windows import sample_period
    from .readers import inventory, read_signal
    from .readers.contents import LogInventory
    from .series.request import Signal, SignalRequest
    from .series.segments import Segment
    from .simulation.engine import simulate
    from .simulation.report import SimulationReport
    from .simulation.request import SimulationRequest
    from .tuning.fromlog import tune_from_log
    from .tuning.result import LogSurvey, LogTuning
    from .tuning.table1 import Tuning, tune_bands


@functools.cache
def _exports() -> dict[str, str]:
    """Each public name and its module, as the ``TYPE_CHECKING`` block above imports them."""
    import ast
    from pathlib import Path

    tree = ast.parse(Path(__file__).read_text(encoding="utf-8"))
    block = next(node for node in tree.body if isinstance(node, ast.If))
    imports = [node for node in block.body if isinstance(node, ast.ImportFrom)]
    return {alias.name: str(imp.module) for imp in imports for alias in imp.names}


def __getattr__(name: str) -> object:
    if name == "__all__":
        return sorted(_exports())
    if name in _exports():
        import importlib

        return getattr(importlib.import_module(f".{_exports()[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
