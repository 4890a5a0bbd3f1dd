"""auvsmc: sliding-mode trajectory tracking of an AUV in the horizontal plane.

Reproduces the adaptive sliding-mode controller of "A novel adaptive sliding mode controller
design for tracking problem of an AUV in the horizontal plane" (Int. J. Dynamics and Control,
DOI 10.1007/s40435-018-0457-4) with its baselines, test conditions, metrics and figures.

Examples
--------
>>> import auvsmc
>>> res = auvsmc.simulate(auvsmc.paper_scenario(), auvsmc.controller("asmc"), seed=0)
>>> res.status
'ok'

The names below are imported on first use (PEP 562), so ``import auvsmc`` is quick and loads
neither numba nor scipy, pandas or matplotlib.
"""

from importlib import metadata as _metadata
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.control.controllers import (
        CONTROLLERS,
        AdaptiveSMC,
        BartoszewiczSMC,
        BoundaryLayerSMC,
        ConstantProportionalSMC,
        ConstantRateSMC,
        ExponentialSMC,
        PowerRateSMC,
        SlidingModeController,
        SuperTwistingSMC,
        controller,
        controller_names,
    )
    from auvsmc.errors import (
        AuvsmcError,
        AuvsmcWarning,
        ConfigError,
        InputError,
        InputTypeError,
        NonFiniteControlError,
        OutputExistsError,
        SamplingWarning,
        SingularControlError,
        StudyMismatchError,
    )
    from auvsmc.model.actuators import RudderLimits
    from auvsmc.model.coefficients import (
        HydrodynamicCoefficients,
        PlantCoefficients,
        plant_coefficients,
    )
    from auvsmc.model.scenario import (
        ChannelNoise,
        ConstantTerm,
        CrossFlowDrag,
        InitialState,
        Noise,
        OceanCurrent,
        ParameterVariation,
        RandomDisturbance,
        Reference,
        Scenario,
        SineDisturbance,
        SinusoidTerm,
        SmoothRampTerm,
        SmoothStepTerm,
        StepDisturbance,
        paper_scenario,
    )
    from auvsmc.sim.batch import simulate_many
    from auvsmc.sim.engine import simulate
    from auvsmc.sim.result import SimulationResult
    from auvsmc.tuning import tune  # noqa: F401 (auvsmc.tune: not in __all__, needs optuna)

__version__ = _metadata.version("auvsmc")

__all__ = [
    "CONTROLLERS",
    "AdaptiveSMC",
    "AuvsmcError",
    "AuvsmcWarning",
    "BartoszewiczSMC",
    "BoundaryLayerSMC",
    "ChannelNoise",
    "ConfigError",
    "ConstantProportionalSMC",
    "ConstantRateSMC",
    "ConstantTerm",
    "CrossFlowDrag",
    "ExponentialSMC",
    "HydrodynamicCoefficients",
    "InitialState",
    "InputError",
    "InputTypeError",
    "Noise",
    "NonFiniteControlError",
    "OceanCurrent",
    "OutputExistsError",
    "ParameterVariation",
    "PlantCoefficients",
    "PowerRateSMC",
    "RandomDisturbance",
    "Reference",
    "RudderLimits",
    "SamplingWarning",
    "Scenario",
    "SimulationResult",
    "SineDisturbance",
    "SingularControlError",
    "SinusoidTerm",
    "SlidingModeController",
    "SmoothRampTerm",
    "SmoothStepTerm",
    "StepDisturbance",
    "StudyMismatchError",
    "SuperTwistingSMC",
    "__version__",
    "controller",
    "controller_names",
    "paper_scenario",
    "plant_coefficients",
    "simulate",
    "simulate_many",
]

#: Where each public name is defined (imported on first access).
_EXPORTS = {
    **dict.fromkeys(
        [
            "CONTROLLERS",
            "AdaptiveSMC",
            "BartoszewiczSMC",
            "BoundaryLayerSMC",
            "ConstantProportionalSMC",
            "ConstantRateSMC",
            "ExponentialSMC",
            "PowerRateSMC",
            "SlidingModeController",
            "SuperTwistingSMC",
            "controller",
            "controller_names",
        ],
        "auvsmc.control.controllers",
    ),
    **dict.fromkeys(
        ["HydrodynamicCoefficients", "PlantCoefficients", "plant_coefficients"],
        "auvsmc.model.coefficients",
    ),
    **dict.fromkeys(
        [
            "ChannelNoise",
            "ConstantTerm",
            "CrossFlowDrag",
            "InitialState",
            "Noise",
            "OceanCurrent",
            "ParameterVariation",
            "RandomDisturbance",
            "Reference",
            "Scenario",
            "SineDisturbance",
            "SinusoidTerm",
            "SmoothRampTerm",
            "SmoothStepTerm",
            "StepDisturbance",
            "paper_scenario",
        ],
        "auvsmc.model.scenario",
    ),
    "RudderLimits": "auvsmc.model.actuators",
    **dict.fromkeys(
        [
            "AuvsmcError",
            "AuvsmcWarning",
            "ConfigError",
            "InputError",
            "InputTypeError",
            "NonFiniteControlError",
            "OutputExistsError",
            "SamplingWarning",
            "SingularControlError",
            "StudyMismatchError",
        ],
        "auvsmc.errors",
    ),
    "simulate_many": "auvsmc.sim.batch",
    "simulate": "auvsmc.sim.engine",
    "SimulationResult": "auvsmc.sim.result",
    # ``tune`` needs optuna (``pip install 'auvsmc[tune]'``), imported on first use.
    "tune": "auvsmc.tuning",
}

# The user's verbs on scenario and study files: load a file, plan a study, run it, read its
# results back (tune is above).
if TYPE_CHECKING:
    from auvsmc.files import load
    from auvsmc.studies import Study, read_results, run_study
__all__ += ["Study", "load", "read_results", "run_study"]
_EXPORTS.update(
    {
        "Study": "auvsmc.studies",
        "load": "auvsmc.files",
        "read_results": "auvsmc.studies",
        "run_study": "auvsmc.studies",
    }
)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
