"""The model spec of a vehicle family: every name, size, unit and check of one model, owned once.

A *vehicle family* is one model (SPEC §10): its state, input, output and sliding-surface
names, the signals a run returns, their units and axis labels, the metric channels, the
divergence bound and the singularity checks. Every layer above ``model`` reads these from the
family's :class:`ModelSpec` (a result carries its spec as ``result.spec``) instead of
repeating the layout by position. The plant derivative, the nominal model the controller
inverts, the packing into kernel inputs and the kernel itself belong to the family's own
modules; the simulation layer registers them with the spec
(:func:`auvsmc.sim.families.register_family`).

The paper's model (SPEC §1, :data:`auvsmc.model.plant.PAPER_SPEC`) is the first family.

Examples
--------
>>> from auvsmc.model.plant import PAPER_SPEC
>>> PAPER_SPEC.states, PAPER_SPEC.inputs
(('v', 'r', 'psi', 'x_n', 'y'), ('delta_s', 'delta_b'))
>>> PAPER_SPEC.error("psi"), PAPER_SPEC.position("delta_b"), PAPER_SPEC.saturated("delta_b")
('e_psi', 'delta_b_act', 'saturated_b')
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cache
from typing import TypeVar

from auvsmc.errors import InputError

__all__ = ["ModelSpec", "family_names", "register_spec", "spec_of"]

T = TypeVar("T")


@dataclass(frozen=True, eq=False)
class ModelSpec:
    """The names, sizes, units and checks of one vehicle family.

    Attributes
    ----------
    family : str
        The family's name (``paper``): the ``family`` key of a scenario file.
    title : str
        One line for listings and reports.
    states : tuple of str
        Plant state names, in the kernel's order (index ``i`` is ``states[i]``).
    inputs : tuple of str
        Actuator (rudder) names, in order.
    input_keys : tuple of str
        One short key per input, the suffix of its metric columns (``max_abs_b``).
    outputs : tuple of str
        Tracked outputs (state names), in order; their errors, desired and measured values
        are named by :meth:`error`, :meth:`desired` and :meth:`measured`.
    surfaces : tuple of str
        Sliding-variable names, one per output channel of the controller.
    disturbances : tuple of str
        Disturbance signals the result logs (accelerations on the plant).
    units : mapping of str to str
        Unit of every signal the result returns (SI symbols, or ``normalized``).
    labels : mapping of str to str
        Axis label of every plotted signal, with its unit.
    symbols : mapping of str to str
        Display symbol of an output or input in tables (``psi`` -> ``ψ``); default the name.
    descriptions : mapping of str to str
        Long name of every signal the result returns (the ``long_name`` of an export).
    titles : mapping of str to str
        Figure title of an input's figure (``Stern rudder δ_s``); default its label.
    path : (str, str) or None
        The states of the position in the horizontal plane (north, east) drawn as the path;
        None: the family has no path figure.
    time_label : str
        Axis label of time.
    divergence_bound : float
        Default state magnitude beyond which a run stops as diverged.
    singular_checks : tuple of str
        What stops a run as ``singular``, one sentence each (empty: nothing).
    unit_system : {"normalized", "SI"}
        The units ``units`` and ``labels`` are in (SPEC §10b); :meth:`in_units` gives the spec
        in the other system.
    si_units, si_labels : mapping of str to str
        ``units`` and ``labels`` of an SI run (empty: the family has no SI reading).
    dimensions : mapping of str to (int, int)
        Per signal, the exponents ``(a, b)`` of the factor ``L^a U^b`` that maps its prime
        (normalized) value to SI (:meth:`scale`); derived signals take their base's.
    thrusters : tuple of str
        The inputs that are tunnel thrusters in this view (SPEC §10c: a command in N in SI,
        named a thruster's); empty in a registered spec.
    """

    family: str
    title: str
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    input_keys: tuple[str, ...]
    outputs: tuple[str, ...]
    surfaces: tuple[str, ...]
    disturbances: tuple[str, ...]
    units: Mapping[str, str] = field(default_factory=dict)
    labels: Mapping[str, str] = field(default_factory=dict)
    symbols: Mapping[str, str] = field(default_factory=dict)
    descriptions: Mapping[str, str] = field(default_factory=dict)
    titles: Mapping[str, str] = field(default_factory=dict)
    path: tuple[str, str] | None = None
    time_label: str = "t"
    divergence_bound: float = 1e6
    singular_checks: tuple[str, ...] = ()
    unit_system: str = "normalized"
    si_units: Mapping[str, str] = field(default_factory=dict)
    si_labels: Mapping[str, str] = field(default_factory=dict)
    dimensions: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    thrusters: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if len(self.input_keys) != len(self.inputs):
            raise InputError(f"{self.family}: input_keys must name each of {self.inputs}")
        if not set(self.outputs) <= set(self.states):
            raise InputError(f"{self.family}: outputs {self.outputs} must be states")
        if len(self.surfaces) != len(self.outputs):
            raise InputError(f"{self.family}: one surface per output, got {self.surfaces}")

    def __reduce__(self) -> tuple[object, tuple[str, str, tuple[str, ...]]]:
        # A spec travels (to worker processes, in pickled results) by its family name and unit
        # system: the receiving process has the one registered instance and its SI view.
        return _spec_in_units, (self.family, self.unit_system, self.thrusters)

    def in_units(self, system: str, thrusters: tuple[str, ...] = ()) -> ModelSpec:
        """This family's spec with the units and labels of ``system`` ("normalized" or "SI"),
        the inputs ``thrusters`` named and measured as tunnel thrusters (SPEC §10c).

        Raises
        ------
        InputError
            If the family has no SI reading (its spec gives no ``si_units``).
        """
        return _spec_in_units(self.family, system, tuple(thrusters))

    def scale(self, signal: str, length: float, speed: float) -> float:
        """The factor ``L^a U^b`` that maps the prime value of ``signal`` to SI at the hull
        length ``length`` (m) and speed ``speed`` (m/s); 1 for a signal without dimensions."""
        a, b = self._base_entry(self.dimensions, signal) or (0, 0)
        return float(length**a * speed**b)

    # --- derived names: the one convention of every family ------------------------------------

    def index(self, state: str) -> int:
        """Position of ``state`` in the state vector."""
        return self.states.index(state)

    # The names derived from a base signal (one convention for every family).
    #: ``error(output)``: the tracking error, ``e_<output>`` (output minus desired).
    error = staticmethod("e_{}".format)
    #: ``desired(output)``: the desired output, ``<output>_d``.
    desired = staticmethod("{}_d".format)
    #: ``measured(output)``: the measured output (state plus noise), ``<output>_m``.
    measured = staticmethod("{}_m".format)
    #: ``position(input)``: the applied position of an input (the actuator's output),
    #: ``<input>_act``.
    position = staticmethod("{}_act".format)

    def key(self, name: str) -> str:
        """The metric suffix of an input (``delta_b`` -> ``b``)."""
        return self.input_keys[self.inputs.index(name)]

    def saturated(self, name: str) -> str:
        """The signal flagging samples at which a limit acts on an input."""
        return f"saturated_{self.key(name)}"

    @property
    def errors(self) -> tuple[str, ...]:
        """The error signals, one per output."""
        return tuple(self.error(o) for o in self.outputs)

    @property
    def positions(self) -> tuple[str, ...]:
        """The applied-position signals, one per input."""
        return tuple(self.position(i) for i in self.inputs)

    @property
    def observation(self) -> tuple[str, ...]:
        """What a controller observes, in order: errors, surfaces, then the states."""
        return (*self.errors, *self.surfaces, *self.states)

    def signal_names(self, controller_states: tuple[str, ...] = ()) -> tuple[str, ...]:
        """Every signal of a run, in export order (SPEC §5, then the actuators of SPEC §9).

        ``t``, the states, the measured, desired and error signals of the outputs, the
        surfaces, the inputs, the controller's states, the disturbances, the input positions
        and the saturation flags.
        """
        return (
            "t",
            *self.states,
            *(self.measured(o) for o in self.outputs),
            *(self.desired(o) for o in self.outputs),
            *self.errors,
            *self.surfaces,
            *self.inputs,
            *controller_states,
            *self.disturbances,
            *self.positions,
            *(self.saturated(i) for i in self.inputs),
        )

    def label(self, signal: str) -> str:
        """The axis label of a signal (its name and unit if the spec gives no label)."""
        if signal in self.labels:
            return self.labels[signal]
        unit = self.unit(signal)
        return f"{signal} ({unit})" if unit else signal

    def unit(self, signal: str) -> str:
        """The unit of a signal (derived signals take their base's unit; ``""`` if unknown)."""
        unit = self._base_entry(self.units, signal)
        if unit is not None:
            return unit
        if signal.startswith("saturated_"):
            return "1"
        return ""

    @staticmethod
    def _base_entry(table: Mapping[str, T], signal: str) -> T | None:
        # The entry of a signal, or of its base for a derived one (e_y, y_d, y_m, delta_s_act).
        if signal in table:
            return table[signal]
        for prefix, suffix in (("e_", ""), ("", "_d"), ("", "_m"), ("", "_act")):
            base = signal.removeprefix(prefix).removesuffix(suffix)
            if base != signal and base in table:
                return table[base]
        return None


_SPECS: dict[str, ModelSpec] = {}


def register_spec(spec: ModelSpec) -> ModelSpec:
    """Make ``spec`` known by its family name (registering the same spec again is a no-op).

    Raises
    ------
    ValueError
        If another spec already has that family name.
    """
    known = _SPECS.get(spec.family)
    if known is not None and known is not spec:
        raise InputError(f"family: {spec.family!r} is already registered with another spec")
    _SPECS[spec.family] = spec
    return spec


def spec_of(family: str) -> ModelSpec:
    """The spec of a registered family.

    Raises
    ------
    ValueError
        Naming the family and the known ones.
    """
    if family not in _SPECS:
        # The built-in families' specs live in the model layer: loaded on first use (a study
        # table read in a fresh process names its family before any scenario is built).
        import auvsmc.model.plant
        import auvsmc.model.torpedo_scenario  # noqa: F401
    try:
        return _SPECS[family]
    except KeyError:
        known = ", ".join(sorted(_SPECS))
        raise InputError(f"family: unknown vehicle family {family!r}; known: {known}") from None


@cache
def _spec_in_units(family: str, system: str, thrusters: tuple[str, ...] = ()) -> ModelSpec:
    # One view per family, unit system and thrusters (cached: results compare their spec by
    # identity).
    spec = spec_of(family)
    if system == spec.unit_system and not thrusters:
        return spec
    if system == "SI":
        if not spec.si_units:
            raise InputError(f"vehicle.units: the {family!r} family has no {system!r} reading")
        spec = replace(
            spec,
            units=spec.si_units,
            labels=spec.si_labels,
            time_label="t (s)",
            descriptions={**spec.descriptions, "t": "time"},
            unit_system="SI",
        )
    elif system != "normalized":
        raise InputError(f"vehicle.units: must be 'normalized' or 'SI', got {system!r}")
    return _with_thrusters(spec, thrusters) if thrusters else spec


def _with_thrusters(spec: ModelSpec, thrusters: tuple[str, ...]) -> ModelSpec:
    # A tunnel thruster's command: a force (N in SI), named a thruster's, not a rudder's.
    unknown = set(thrusters) - set(spec.inputs)
    if unknown:
        raise InputError(f"vehicle.inputs: {sorted(unknown)} are not inputs of {spec.family!r}")
    unit = "N" if spec.unit_system == "SI" else "normalized"
    units, labels, symbols = dict(spec.units), dict(spec.labels), dict(spec.symbols)
    descriptions, titles = dict(spec.descriptions), dict(spec.titles)
    for name in thrusters:
        key = spec.key(name)
        units[name] = unit
        symbols[name] = f"T{key}"
        labels[name] = f"T_{key} ({unit})"
        titles[name] = titles.get(name, name).replace("rudder", "thruster").replace("δ", "T")
        for signal in (name, spec.position(name), spec.saturated(name)):
            if signal in descriptions:
                text = descriptions[signal].replace("rudder", "thruster")
                descriptions[signal] = text.replace("δ", "T")
    return replace(
        spec,
        units=units,
        labels=labels,
        symbols=symbols,
        descriptions=descriptions,
        titles=titles,
        thrusters=thrusters,
    )


def family_names() -> tuple[str, ...]:
    """The registered families, in registration order."""
    return tuple(_SPECS)
