"""Simulation (SPEC §4-§6): the compiled closed loop, one run, many runs, results, metrics.

Owns the vehicle families (``families``: each family's scenario type, engine and episode;
the paper's in ``paper_family``, ``paper_engine``, ``paper_episode``), the paper's closed-loop
kernel (zero-order hold, RK4; its named inputs in ``kernel_inputs``, the sample step in
``sample_step``, the rudders' actuator step in ``rudders``), :func:`simulate`,
:func:`simulate_many`, the :class:`SimulationResult` with its exports, and every SPEC §6
metric with its windows.

May import: :mod:`auvsmc.model`, :mod:`auvsmc.control` and the top-level helpers.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.sim.batch import simulate_many
    from auvsmc.sim.defaults import CHUNK_SIZE
    from auvsmc.sim.engine import simulate
    from auvsmc.sim.kernel_inputs import STATUS_CODES
    from auvsmc.sim.metrics import (
        HighFrequencyContent,
        MetricSettings,
        adaptive_gain,
        chattering_index,
        control_effort,
        convergence_time,
        high_frequency_content,
        iae,
        ise,
        itae,
        noise_sensitivity,
        reaching_time,
        rms,
        summary,
    )
    from auvsmc.sim.result import SimulationResult

__all__ = [
    "CHUNK_SIZE",
    "STATUS_CODES",
    "HighFrequencyContent",
    "MetricSettings",
    "SimulationResult",
    "adaptive_gain",
    "chattering_index",
    "control_effort",
    "convergence_time",
    "high_frequency_content",
    "iae",
    "ise",
    "itae",
    "noise_sensitivity",
    "reaching_time",
    "rms",
    "simulate",
    "simulate_many",
    "summary",
]

_EXPORTS = {
    "simulate": "auvsmc.sim.engine",
    "CHUNK_SIZE": "auvsmc.sim.defaults",
    "simulate_many": "auvsmc.sim.batch",
    "SimulationResult": "auvsmc.sim.result",
    "STATUS_CODES": "auvsmc.sim.kernel_inputs",
    "HighFrequencyContent": "auvsmc.sim.metrics",
    "MetricSettings": "auvsmc.sim.metrics",
    "adaptive_gain": "auvsmc.sim.metrics",
    "chattering_index": "auvsmc.sim.metrics",
    "control_effort": "auvsmc.sim.metrics",
    "convergence_time": "auvsmc.sim.metrics",
    "high_frequency_content": "auvsmc.sim.metrics",
    "iae": "auvsmc.sim.metrics",
    "ise": "auvsmc.sim.metrics",
    "itae": "auvsmc.sim.metrics",
    "noise_sensitivity": "auvsmc.sim.metrics",
    "reaching_time": "auvsmc.sim.metrics",
    "rms": "auvsmc.sim.metrics",
    "summary": "auvsmc.sim.metrics",
}

# Vehicle families (SPEC §10), the arrays one process reuses, and the check of a
# reference against the rudders before a run.
if TYPE_CHECKING:
    from auvsmc.sim.families import (
        Episode,
        Family,
        RunRequest,
        family_named,
        family_of,
        register_family,
    )
    from auvsmc.sim.feasibility import equivalent_control, reference_feasibility
    from auvsmc.sim.workspace import Workspace
__all__ += [
    "Episode",
    "Family",
    "RunRequest",
    "Workspace",
    "equivalent_control",
    "family_named",
    "family_of",
    "reference_feasibility",
    "register_family",
]
_EXPORTS.update(
    {
        "Episode": "auvsmc.sim.families",
        "Family": "auvsmc.sim.families",
        "RunRequest": "auvsmc.sim.families",
        "family_named": "auvsmc.sim.families",
        "family_of": "auvsmc.sim.families",
        "register_family": "auvsmc.sim.families",
        "Workspace": "auvsmc.sim.workspace",
        "equivalent_control": "auvsmc.sim.feasibility",
        "reference_feasibility": "auvsmc.sim.feasibility",
    }
)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
