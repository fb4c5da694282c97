"""vibtool: find and suppress vibrations in physical human-robot interaction.

The time-domain vibration observer and controller of Lecours, Otis, Belzile
and Gosselin (Mechatronics, 2016) as a library and a command-line tool.
"""

from .config import PRESETS, ObserverConfig, load_config, preset
from .errors import ConfigError, DataError, InputError, VibtoolError, VibtoolWarning
from .observer import ObserverResult, control_ratio, observe
from .streaming import StreamChunk, StreamingObserver
from .windows import WindowSizes, sample_period, window_sizes

__version__ = "0.1.0"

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
