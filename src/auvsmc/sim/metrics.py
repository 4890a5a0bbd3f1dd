"""Performance metrics of a run (SPEC §6); windows and tolerances are parameters.

Every function takes a :class:`~auvsmc.sim.result.SimulationResult` (or its signals) and returns
floats. A window that the run does not cover (e.g. a failed run that stopped early) gives NaN.
Frequencies are in cycles per normalized time unit ("Hz" of the normalized time).
"""

from __future__ import annotations

import functools
import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, Field

from auvsmc.errors import InputError
from auvsmc.model.bounds import STRICT_NUMBERS
from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.spec import ModelSpec
from auvsmc.sim.result import SimulationResult

__all__ = [
    "HighFrequencyContent",
    "MetricSettings",
    "adaptive_gain",
    "band_content",
    "chattering_index",
    "control_effort",
    "convergence_time",
    "covers",
    "disturbance_onset",
    "high_frequency_content",
    "iae",
    "ise",
    "itae",
    "noise_sensitivity",
    "periodogram",
    "reaching_time",
    "rms",
    "scenario_onset",
    "summary",
    "window_slice",
]

#: Start of the steady window [15, T] of the RMS error (SPEC §6).
STEADY_START = 15.0
#: Start of the window [12, T] of the chattering measures (SPEC §6).
CHATTERING_START = 12.0
#: ``|s_i|`` within which a surface counts as reached (:func:`reaching_time`).
REACHING_TOL = 1e-3


def _window(res: SimulationResult, window: tuple[float, float] | None) -> slice:
    # The samples with lo <= t <= hi (to 1e-9), as a slice: views, not copies, of the signals.
    t = res["t"]
    if window is None:
        return slice(0, t.size)
    lo, hi = window
    if lo > hi:
        raise InputError(f"window: start must not exceed end, got {window}")
    return window_slice(t, window)


def window_slice(t: NDArray[np.float64], window: tuple[float, float]) -> slice:
    """The samples of the time grid ``t`` with ``lo <= t <= hi`` (to 1e-9), as a slice (a
    run's signals, or the lane engine's sample indices on the full grid)."""
    lo, hi = window
    return slice(
        int(np.searchsorted(t, lo - 1e-9, "left")), int(np.searchsorted(t, hi + 1e-9, "right"))
    )


def _end(res: SimulationResult) -> float:
    # T of SPEC §6: the scenario's duration (a failed run that stopped early then leaves the
    # default windows uncovered, so they give NaN), else the last sample.
    return res.scenario.duration if res.scenario is not None else res.duration


def _steady(res: SimulationResult, window: tuple[float, float] | None) -> tuple[float, float]:
    # A run shorter than the window's start gets an empty window at its start: NaN.
    return window if window is not None else (STEADY_START, max(STEADY_START, _end(res)))


def _chattering(res: SimulationResult, window: tuple[float, float] | None) -> tuple[float, float]:
    if window is not None:
        return window
    return CHATTERING_START, max(CHATTERING_START, _end(res))


def _covers(res: SimulationResult, window: tuple[float, float] | None) -> bool:
    if window is None:
        return True
    return len(res) > 0 and covers(res.duration, window)


def covers(duration: float, window: tuple[float, float]) -> bool:
    """True if a run whose last sample is at ``duration`` covers ``window`` (a metric over a
    window the run does not reach is NaN)."""
    return window[1] > window[0] and duration >= window[1] - 1e-9


def _error(res: SimulationResult, channel: str) -> NDArray[np.float64]:
    # The tracking error of an output channel, named by the run's model spec.
    outputs = res.spec.outputs
    if channel not in outputs:
        allowed = " or ".join(repr(o) for o in outputs)
        raise InputError(f"channel: must be {allowed}, got {channel!r}")
    return res[res.spec.error(channel)]


def _integral(t: NDArray[np.float64], f: NDArray[np.float64]) -> float:
    # Samples are on the uniform grid t_k = k Ts: the trapezoidal rule with a constant step.
    return float(np.trapezoid(f, dx=float(t[1] - t[0]))) if t.size > 1 else 0.0


def _whole(res: SimulationResult, window: tuple[float, float] | None) -> tuple[float, float]:
    # [0, T]: a failed run that stopped early does not cover it, so its integrals are NaN
    # (a run cut short would otherwise rank as better).
    return window if window is not None else (0.0, _end(res))


def iae(res: SimulationResult, channel: str, window: tuple[float, float] | None = None) -> float:
    """Integral of ``|e|`` over ``window`` (default ``[0, T]``), trapezoidal rule."""
    window = _whole(res, window)
    if not _covers(res, window):
        return math.nan
    m = _window(res, window)
    return _integral(res["t"][m], np.abs(_error(res, channel)[m]))


def ise(res: SimulationResult, channel: str, window: tuple[float, float] | None = None) -> float:
    """Integral of ``e^2`` over ``window`` (default ``[0, T]``)."""
    window = _whole(res, window)
    if not _covers(res, window):
        return math.nan
    m = _window(res, window)
    return _integral(res["t"][m], _error(res, channel)[m] ** 2)


def itae(res: SimulationResult, channel: str, window: tuple[float, float] | None = None) -> float:
    """Integral of ``t |e|`` over ``window`` (default ``[0, T]``)."""
    window = _whole(res, window)
    if not _covers(res, window):
        return math.nan
    m = _window(res, window)
    t = res["t"][m]
    return _integral(t, t * np.abs(_error(res, channel)[m]))


def rms(res: SimulationResult, channel: str, window: tuple[float, float] | None = None) -> float:
    """Root-mean-square error over the steady window (default ``[15, T]``)."""
    window = _steady(res, window)
    if not _covers(res, window):
        return math.nan
    e = _error(res, channel)[_window(res, window)]
    return float(np.sqrt(np.mean(e**2))) if e.size else math.nan


def convergence_time(
    res: SimulationResult, channel: str, tol: float = 0.05, until: float | None = None
) -> float:
    """Smallest ``t`` with ``|e(tau)| <= tol`` for every sample ``tau`` in ``[t, until)``.

    ``until`` defaults to the disturbance onset t_dist (the earliest disturbance start of the
    run's scenario: 5 in the paper), or T if there is none. Returns ``inf`` if the error is not
    within ``tol`` at the last sample before ``until`` (never converged), NaN if the run
    stopped before ``until``.
    """
    if until is None:
        until = disturbance_onset(res)
    if tol <= 0:
        raise InputError(f"tol: must be > 0, got {tol}")
    if not _covers(res, (0.0, until)):
        return math.nan
    t = res["t"]
    before = t < until - 1e-9
    e = np.abs(_error(res, channel)[before])
    outside = np.flatnonzero(e > tol)
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last + 1 >= e.size:
        return math.inf
    return float(t[last + 1])


def disturbance_onset(res: SimulationResult) -> float:
    """t_dist of SPEC §6: the earliest disturbance start of the run's scenario, else T."""
    return scenario_onset(res.scenario, _end(res))


def scenario_onset(scenario: object, end: float) -> float:
    """t_dist of a scenario: its earliest disturbance start, else ``end`` (T)."""
    # A family without disturbances (no such field) has its window up to T.
    starts = [d.start for d in getattr(scenario, "disturbances", ())]
    return min(starts) if starts else end


def reaching_time(res: SimulationResult, index: int, tol: float = REACHING_TOL) -> float:
    """First ``t`` at which ``s_i`` changes sign from ``s_i(0)``, or ``|s_i| <= tol``.

    ``index`` counts the run's surfaces from 1 (1 or 2 for the paper's); returns ``inf`` if
    neither happens.
    """
    surfaces = res.spec.surfaces
    if not (isinstance(index, int) and 1 <= index <= len(surfaces)):
        raise InputError(f"index: must be in 1..{len(surfaces)}, got {index}")
    s = res[surfaces[index - 1]]
    if s.size == 0:
        return math.nan
    sign0 = np.sign(s[0])
    hit = (np.abs(s) <= tol) | (np.sign(s) != sign0)
    idx = np.flatnonzero(hit)
    return float(res["t"][idx[0]]) if idx.size else math.inf


def control_effort(res: SimulationResult, rudder: str) -> dict[str, float]:
    """``{"effort": int delta^2 dt, "max_abs": max |delta|, "max_rate": max |delta'|}``.

    The rudder is held on each sample interval, so the integral is the sum of
    ``delta_k^2 Ts``; the rate is the finite difference over ``Ts``.
    """
    d = _rudder(res, rudder)
    t = res["t"]
    if res.status == "singular":
        # The failing sample has no rudder command (NaN): leave it out.
        d, t = d[:-1], t[:-1]
    if d.size < 2:
        return {"effort": math.nan, "max_abs": math.nan, "max_rate": math.nan}
    ts = float(t[1] - t[0])
    return {
        "effort": float(np.sum(d[:-1] ** 2) * ts),
        "max_abs": float(np.max(np.abs(d))),
        "max_rate": float(np.max(np.abs(np.diff(d))) / ts),
    }


def _rudder(res: SimulationResult, rudder: str) -> NDArray[np.float64]:
    # An input of the run's spec, or its position.
    allowed = (*res.spec.inputs, *res.spec.positions)
    if rudder not in allowed:
        raise InputError(f"rudder: must be one of {', '.join(allowed)}, got {rudder!r}")
    return res[rudder]


def chattering_index(
    res: SimulationResult, rudder: str, window: tuple[float, float] | None = None
) -> float:
    """Total variation of the rudder per unit time over ``window`` (default ``[12, T]``).

    ``sum |delta_{k+1} - delta_k| / (window length)`` (rad per normalized time).
    """
    window = _chattering(res, window)
    if not _covers(res, window):
        return math.nan
    d = _rudder(res, rudder)[_window(res, window)]
    return float(np.sum(np.abs(np.diff(d))) / (window[1] - window[0]))


@functools.lru_cache(maxsize=8)
def _hann(n: int) -> tuple[NDArray[np.float64], float]:
    # The window and its energy w . w. scipy.signal is imported here, on the first spectrum,
    # not with auvsmc (about 1 s). The energy is computed once: np.dot is a BLAS call, whose
    # threads then spin beside every run of a process that computes spectra.
    from scipy.signal import get_window

    window = get_window("hann", n)
    window.setflags(write=False)
    return window, float(np.dot(window, window))


def _spectrum(
    res: SimulationResult, rudder: str, window: tuple[float, float] | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], float] | None:
    """One-sided Hann-windowed periodogram (power spectral density) of the mean-removed rudder.

    The same estimate as ``scipy.signal.periodogram(x, fs, window="hann", detrend=False)``
    (a test checks it), computed with one real FFT: scipy's general routine costs four times
    as much, which matters for batches of thousands of runs. Without a taper, leakage of the
    large slow tracking component (0.16 Hz) would swamp the band above the cutoff.
    Returns ``(freqs, psd, df)``.
    """
    window = _chattering(res, window)
    if not _covers(res, window):
        return None
    m = _window(res, window)
    d = _rudder(res, rudder)[m]
    t = res["t"][m]
    if d.size < 4:
        return None
    return periodogram(d, 1.0 / float(t[1] - t[0]))


def periodogram(
    d: NDArray[np.float64], fs: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """``(freqs, psd, df)`` of :func:`_spectrum` for samples ``d`` at rate ``fs``, along the
    last axis (one rudder window, or one row per run: the lane engine's batch)."""
    from scipy.fft import rfft, rfftfreq

    n = d.shape[-1]
    w, energy = _hann(n)
    psd = np.abs(rfft((d - d.mean(axis=-1, keepdims=True)) * w)) ** 2 / (fs * energy)
    # One-sided: double every bin but DC (and Nyquist for an even length).
    psd[..., 1 : n // 2 + 1 if n % 2 else n // 2] *= 2.0
    freqs = rfftfreq(n, 1.0 / fs)
    return freqs, psd, fs / n


class HighFrequencyContent(NamedTuple):
    """What a rudder carries above the chattering cutoff (:func:`high_frequency_content`)."""

    #: Share of the mean-removed power above the cutoff (0..1).
    share: float
    #: RMS of the content above the cutoff (rad): the chattering amplitude.
    amplitude: float


def high_frequency_content(
    res: SimulationResult,
    rudder: str,
    window: tuple[float, float] | None = None,
    cutoff: float = 1.0,
) -> HighFrequencyContent:
    """The rudder's content above ``cutoff`` over ``window`` ([12, T]): its share of the
    mean-removed power, and its RMS in rad (the chattering amplitude).

    Hann-windowed periodogram (:func:`_spectrum`); ``cutoff`` in cycles per normalized time
    (default 1). The amplitude is the square root of the power above the cutoff: a smooth
    rudder following the 0.16 Hz reference has almost none. NaN for both when the run does not
    cover the window.
    """
    return _content(_spectrum(res, rudder, window), cutoff)


def _content(
    spec: tuple[NDArray[np.float64], NDArray[np.float64], float] | None, cutoff: float
) -> HighFrequencyContent:
    if spec is None:
        return HighFrequencyContent(math.nan, math.nan)
    share, amplitude = band_content(spec, cutoff)
    return HighFrequencyContent(float(share), float(amplitude))


def band_content(
    spec: tuple[NDArray[np.float64], NDArray[np.float64], float], cutoff: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The share of the power above ``cutoff`` and its RMS, per row of a :func:`periodogram`."""
    freqs, psd, df = spec
    total = psd.sum(axis=-1)
    high = psd[..., freqs > cutoff].sum(axis=-1)
    share = np.divide(high, total, out=np.zeros_like(total), where=total > 0)
    return share, np.sqrt(high * df)


def noise_sensitivity(
    noisy: SimulationResult,
    clean: SimulationResult,
    rudder: str,
    window: tuple[float, float] | None = None,
) -> float:
    """Chattering index with noise divided by the chattering index without (same scenario)."""
    base = chattering_index(clean, rudder, window)
    if math.isnan(base):
        return math.nan
    return chattering_index(noisy, rudder, window) / base if base > 0 else math.inf


def adaptive_gain(res: SimulationResult, index: int) -> dict[str, float]:
    """Final and maximum ``Khat_i``; NaN for controllers without adaptive gains."""
    name = f"k_hat_{index}"
    if name not in res.signals or len(res) == 0:
        return {"final": math.nan, "max": math.nan}
    k = res[name]
    return {"final": float(k[-1]), "max": float(np.max(k))}


#: A family's own metrics (SPEC §11: the path of a guided vehicle): family -> (column names,
#: ``fn(result) -> {name: value}``), added after the SPEC §6 metrics of every row.
_FAMILY_METRICS: dict[str, tuple[tuple[str, ...], Any]] = {}


def register_family_metrics(family: str, names: tuple[str, ...], fn: Any) -> None:
    """Add the metrics ``names`` that ``fn(result)`` computes to every summary row of a family
    (its study columns too): done once, by the family's module."""
    _FAMILY_METRICS[family] = (tuple(names), fn)


def summary_columns(spec: ModelSpec = PAPER_SPEC) -> tuple[str, ...]:
    """The keys of :func:`summary` for a family, in its order (the columns of a study's
    results): per output, per surface, per input, per adaptive gain, per input position."""
    names = ["status"]
    for ch in spec.outputs:
        names += [f"iae_{ch}", f"ise_{ch}", f"itae_{ch}", f"rms_{ch}", f"convergence_time_{ch}"]
    names += [f"reaching_time_s{i}" for i in range(1, len(spec.surfaces) + 1)]
    for short in spec.input_keys:
        names += [
            f"effort_{short}",
            f"max_abs_{short}",
            f"max_rate_{short}",
            f"chattering_{short}",
            f"hf_share_{short}",
            f"hf_amplitude_{short}",
        ]
    for i in range(1, len(spec.surfaces) + 1):
        names += [f"k_hat_{i}_final", f"k_hat_{i}_max"]
    for short in spec.input_keys:
        names += [f"chattering_{short}_act", f"hf_share_{short}_act", f"hf_amplitude_{short}_act"]
    names += [f"saturated_{short}" for short in spec.input_keys]
    if spec.family not in _FAMILY_METRICS:  # a built-in family registers them on import
        from auvsmc.sim.families import families

        families()
    names += list(_FAMILY_METRICS.get(spec.family, ((), None))[0])
    return tuple(names)


def summary(
    res: SimulationResult,
    steady_window: tuple[float, float] | None = None,
    chattering_window: tuple[float, float] | None = None,
    tol: float = 0.05,
    until: float | None = None,
    cutoff: float = 1.0,
) -> dict[str, Any]:
    """Every SPEC §6 metric of one run as one flat row (the noise sensitivity needs two runs).

    Windows default to ``[15, T]`` (RMS) and ``[12, T]`` (chattering). The rudder metrics are
    computed for each input of the run's spec (the paper's ``delta_s``, ``delta_b``) and the
    chattering ones also for their positions (suffix ``_act``, SPEC §9); ``saturated_<key>``
    is the share of the samples at which a limit acts on that input.
    """
    spec = res.spec
    row: dict[str, Any] = {"status": res.status}
    for ch in spec.outputs:
        row[f"iae_{ch}"] = iae(res, ch)
        row[f"ise_{ch}"] = ise(res, ch)
        row[f"itae_{ch}"] = itae(res, ch)
        row[f"rms_{ch}"] = rms(res, ch, steady_window)
        row[f"convergence_time_{ch}"] = convergence_time(res, ch, tol, until)
    for i in range(1, len(spec.surfaces) + 1):
        row[f"reaching_time_s{i}"] = reaching_time(res, i)
    for rudder, short in zip(spec.inputs, spec.input_keys, strict=True):
        for key, value in control_effort(res, rudder).items():
            row[f"{key}_{short}"] = value
        row[f"chattering_{short}"] = chattering_index(res, rudder, chattering_window)
        share, amplitude = high_frequency_content(res, rudder, chattering_window, cutoff)
        row[f"hf_share_{short}"] = share
        row[f"hf_amplitude_{short}"] = amplitude
    for i in range(1, len(spec.surfaces) + 1):
        gain = adaptive_gain(res, i)
        row[f"k_hat_{i}_final"] = gain["final"]
        row[f"k_hat_{i}_max"] = gain["max"]
    for rudder, short in zip(spec.inputs, spec.input_keys, strict=True):
        position = spec.position(rudder)
        known = position in res.signals  # results saved before the actuator model lack it
        row[f"chattering_{short}_act"] = (
            chattering_index(res, position, chattering_window) if known else math.nan
        )
        spectrum = _spectrum(res, position, chattering_window) if known else None
        share, amplitude = _content(spectrum, cutoff)
        row[f"hf_share_{short}_act"] = share
        row[f"hf_amplitude_{short}_act"] = amplitude
    for rudder in spec.inputs:
        flags = res.signals.get(spec.saturated(rudder))
        row[spec.saturated(rudder)] = (
            float(np.mean(flags)) if flags is not None and flags.size else math.nan
        )
    if spec.family in _FAMILY_METRICS:
        names, fn = _FAMILY_METRICS[spec.family]
        values = fn(res)
        row.update({name: values.get(name, math.nan) for name in names})
    return row


class MetricSettings(BaseModel):
    """The ``[metrics]`` section: windows and tolerances of the SPEC §6 metrics.

    The defaults are SPEC §6's: RMS over ``[15, T]``, chattering over ``[12, T]``, convergence
    within 0.05 before the disturbance onset, power above 1 cycle per unit time. A run shorter
    than a window's start gives NaN for that metric, so short scenarios set their own starts.
    """

    model_config = STRICT_NUMBERS

    steady_start: float = Field(STEADY_START, ge=0, description="start of the RMS window")
    chattering_start: float = Field(
        CHATTERING_START, ge=0, description="start of the chattering window"
    )
    tolerance: float = Field(0.05, gt=0, description="convergence tolerance |e| <= tol")
    cutoff: float = Field(1.0, gt=0, description="chattering band: above this frequency")
    disturbance_onset: float | None = Field(
        None, ge=0, description="end of the convergence window; not set: the scenario's"
    )

    def summary(self, result: SimulationResult) -> dict[str, Any]:
        """:func:`auvsmc.sim.metrics.summary` of a run with these settings."""
        end = max(result.scenario.duration if result.scenario else result.duration, 0.0)
        return summary(
            result,
            steady_window=(self.steady_start, max(self.steady_start, end)),
            chattering_window=(self.chattering_start, max(self.chattering_start, end)),
            tol=self.tolerance,
            until=self.disturbance_onset,
            cutoff=self.cutoff,
        )
