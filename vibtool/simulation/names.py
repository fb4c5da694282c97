"""The choice lists of ``simulate`` and ``T_s``, without numpy, so that the CLI starts fast."""

from __future__ import annotations

from ..errors import ConfigError

#: The control period ``T_s`` of both prototypes (section 6) and of every run, seconds.
SAMPLE_PERIOD = 0.002

#: The paper's prototypes of section 7 (parameters in :mod:`.plants`).
PROTOTYPES = ("slider", "iad")
#: Every plant: the prototypes and ``section5``, the one-DOF system of Fig. 7.
PLANTS = (*PROTOTYPES, "section5")
#: The IAD's axes (Table 2: moving inertia 500 kg in X, 325 kg in Y).
AXES = ("x", "y")
#: What the person does; ``profile`` is the open-loop force input of Fig. 8.
SCENARIOS = ("free-move", "stiff-hold", "stiff-move", "profile")
#: The scenarios with a person's arm in the loop (plants slider and iad only).
CLOSED_LOOP_SCENARIOS = ("free-move", "stiff-hold", "stiff-move")
#: What ``eta`` adapts: gains (eq. 14), admittance ``m, c`` (5.1.1), added damping (5.2).
STRATEGIES = ("gain", "admittance", "damping")


def unknown_choice(what: str, value: str, valid: tuple[str, ...]) -> ConfigError:
    """``unknown plant 'crane'; valid plants: slider, iad, section5``."""
    return ConfigError(f"unknown {what} {value!r}; valid {what}s: {', '.join(valid)}")
