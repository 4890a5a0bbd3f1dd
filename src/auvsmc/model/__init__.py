"""The vehicle and its test conditions (SPEC §1, §4): the lowest layer.

Owns the plant coefficients (Table 1, eqs. (1)-(2)), the plant's equations of motion
(eqs. (3)-(7), variation (39)), the time-dependent inputs (references, disturbances, ocean
current and the time tables of the loop), the hull's cross-flow drag (``drag``, the d1, d2 of
eqs. (1)-(2)), the rudders as actuators (limits, servo, delay, dead
band, quantisation), and the validated :class:`Scenario` model with its packed, kernel-ready
form. The scenario's parts: ``bounds`` (shared bounds and field types), ``parts`` (reference,
initial state, parameter variation, noise), ``disturbances`` (disturbances and the ocean
current), ``actuators`` (the rudders); ``scenario`` composes and packs them.

May import: :mod:`auvsmc._jit` and :mod:`auvsmc.io` only; nothing of the other layers.
"""

# The public names, imported on first access (:mod:`auvsmc._lazy`): importing one module of
# the package loads none of the others.
from typing import TYPE_CHECKING

from auvsmc._lazy import lazy_exports

if TYPE_CHECKING:
    from auvsmc.model.actuators import RudderLimits
    from auvsmc.model.coefficients import (
        TABLE1,
        HydrodynamicCoefficients,
        PlantCoefficients,
        plant_coefficients,
    )
    from auvsmc.model.drag import cross_flow_drag
    from auvsmc.model.plant import STATE_NAMES, plant_derivative
    from auvsmc.model.scenario import (
        ChannelNoise,
        ConstantTerm,
        CrossFlowDrag,
        InitialState,
        Noise,
        OceanCurrent,
        PackedScenario,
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

__all__ = [
    "STATE_NAMES",
    "TABLE1",
    "ChannelNoise",
    "ConstantTerm",
    "CrossFlowDrag",
    "HydrodynamicCoefficients",
    "InitialState",
    "Noise",
    "OceanCurrent",
    "PackedScenario",
    "ParameterVariation",
    "PlantCoefficients",
    "RandomDisturbance",
    "Reference",
    "RudderLimits",
    "Scenario",
    "SineDisturbance",
    "SinusoidTerm",
    "SmoothRampTerm",
    "SmoothStepTerm",
    "StepDisturbance",
    "cross_flow_drag",
    "paper_scenario",
    "plant_coefficients",
    "plant_derivative",
]

_EXPORTS = {
    "TABLE1": "auvsmc.model.coefficients",
    "HydrodynamicCoefficients": "auvsmc.model.coefficients",
    "PlantCoefficients": "auvsmc.model.coefficients",
    "plant_coefficients": "auvsmc.model.coefficients",
    "ChannelNoise": "auvsmc.model.scenario",
    "ConstantTerm": "auvsmc.model.scenario",
    "CrossFlowDrag": "auvsmc.model.scenario",
    "InitialState": "auvsmc.model.scenario",
    "Noise": "auvsmc.model.scenario",
    "OceanCurrent": "auvsmc.model.scenario",
    "PackedScenario": "auvsmc.model.scenario",
    "ParameterVariation": "auvsmc.model.scenario",
    "RandomDisturbance": "auvsmc.model.scenario",
    "Reference": "auvsmc.model.scenario",
    "RudderLimits": "auvsmc.model.actuators",
    "Scenario": "auvsmc.model.scenario",
    "SineDisturbance": "auvsmc.model.scenario",
    "SinusoidTerm": "auvsmc.model.scenario",
    "SmoothRampTerm": "auvsmc.model.scenario",
    "SmoothStepTerm": "auvsmc.model.scenario",
    "StepDisturbance": "auvsmc.model.scenario",
    "paper_scenario": "auvsmc.model.scenario",
    "STATE_NAMES": "auvsmc.model.plant",
    "cross_flow_drag": "auvsmc.model.drag",
    "plant_derivative": "auvsmc.model.plant",
}

# The vehicle family's spec (SPEC §10): names, sizes and units of the paper's model.
if TYPE_CHECKING:
    from auvsmc.model.plant import NO_FORCING, PAPER_SPEC, Forcing
    from auvsmc.model.spec import ModelSpec, family_names, register_spec, spec_of
__all__ += [
    "NO_FORCING",
    "PAPER_SPEC",
    "Forcing",
    "ModelSpec",
    "family_names",
    "register_spec",
    "spec_of",
]
_EXPORTS.update(
    {
        "Forcing": "auvsmc.model.plant",
        "NO_FORCING": "auvsmc.model.plant",
        "PAPER_SPEC": "auvsmc.model.plant",
        "ModelSpec": "auvsmc.model.spec",
        "family_names": "auvsmc.model.spec",
        "register_spec": "auvsmc.model.spec",
        "spec_of": "auvsmc.model.spec",
    }
)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
