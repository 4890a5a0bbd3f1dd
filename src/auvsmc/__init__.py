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
"""

from importlib import metadata as _metadata

from auvsmc.control.controllers import (
    CONTROLLERS,
    AdaptiveSMC,
    BartoszewiczSMC,
    BoundaryLayerSMC,
    ConstantProportionalSMC,
    ConstantRateSMC,
    ExponentialSMC,
    PowerRateSMC,
    SamplingWarning,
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
    SingularControlError,
    StudyMismatchError,
)
from auvsmc.model.coefficients import (
    HydrodynamicCoefficients,
    PlantCoefficients,
    plant_coefficients,
)
from auvsmc.model.scenario import (
    ChannelNoise,
    ConstantTerm,
    InitialState,
    Noise,
    OceanCurrent,
    ParameterVariation,
    RandomDisturbance,
    Reference,
    RudderLimits,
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


def __getattr__(name: str) -> object:
    """``auvsmc.tune`` (:func:`auvsmc.tuning.tune`), imported on first use: it needs optuna
    (``pip install 'auvsmc[tune]'``), which ``import auvsmc`` does not."""
    if name == "tune":
        from auvsmc.tuning import tune

        return tune
    raise AttributeError(f"module 'auvsmc' has no attribute {name!r}")
