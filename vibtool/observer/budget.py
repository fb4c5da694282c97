"""The one memory budget: a buffer sized from an option is checked before it is allocated,
so ``1e12`` s of window is a ConfigError naming the option, not a bare ``MemoryError``."""

from __future__ import annotations

import os

from ..errors import ConfigError, number

#: Bytes the working buffers of one observer, FFT or simulation run may take. A window
#: longer than the log is sized to the log (see the observer), so only windows that would
#: be held whole (streaming) or spectra and simulations of absurd size reach it.
MEMORY_BUDGET = 2**30

_UNITS = ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")


def size_text(nbytes: float) -> str:
    """A byte count for a message, three digits: ``1 GiB``, ``1.5 KiB``, ``1.2e+24 bytes``."""
    value = float(nbytes)
    for unit in _UNITS:
        if value < 1024:
            return f"{number(value, 3)} {unit}"
        value /= 1024
    return f"{number(float(nbytes), 3)} bytes"


def check_budget(nbytes: int | float, what: str, fix: str) -> None:
    """Refuse, as a ConfigError ``"<what> would take <size>, more than ...; <fix>"``, a buffer
    of ``nbytes`` over :data:`MEMORY_BUDGET`; ``what`` names the parameter that sized it."""
    if nbytes > MEMORY_BUDGET:
        raise ConfigError(
            f"{what} would take {size_text(nbytes)}, more than vibtool's memory budget "
            f"of {size_text(MEMORY_BUDGET)}; {fix}"
        )


def free_memory() -> int | None:
    """Bytes this process may still allocate (``MemAvailable``, within ``RLIMIT_AS``), or None."""
    free = _meminfo("/proc/meminfo", "MemAvailable:")
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):  # no resource module (Windows)
        return free
    used = _meminfo(f"/proc/{os.getpid()}/status", "VmSize:")
    if soft == resource.RLIM_INFINITY or used is None:
        return free
    left = max(soft - used, 0)
    return left if free is None else min(free, left)


def _meminfo(path: str, key: str) -> int | None:
    try:
        with open(path, encoding="ascii") as lines:
            for line in lines:
                if line.startswith(key):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None
