"""The terminal tables of the study commands: a study's headline medians with its failure rates,
a report's failures with their intervals and its ranking (``montecarlo``, ``sweep``, ``report``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rich.markup import escape
from rich.table import Table

from auvsmc.cli.common import header, time_note

if TYPE_CHECKING:
    from auvsmc.model.spec import ModelSpec

__all__ = ["failures_table", "ranking_table", "study_table"]


def _shown(spec: ModelSpec | None, actuated: bool, frame: Any) -> tuple[str, ...]:
    """The headline columns of a family: each output's RMS, then the inputs' chattering and
    the last input's high-frequency amplitude (the paper's: rms_y, rms_psi, chattering_s,
    chattering_b, hf_amplitude_b); where the applied rudder differs from the command, the
    last input's applied amplitude and saturated share first; then a family's own headline
    metric (the torpedo's cross-track RMS) when the table has it."""
    from auvsmc.model.plant import PAPER_SPEC

    spec = spec or PAPER_SPEC
    rms = [f"rms_{o}" for o in spec.outputs]
    last = spec.input_keys[-1]
    if actuated:
        keys = [*rms, f"hf_amplitude_{last}_act", f"saturated_{last}", f"chattering_{last}"]
        keys.append(f"hf_amplitude_{last}")
    else:
        keys = [*rms, *(f"chattering_{k}" for k in spec.input_keys), f"hf_amplitude_{last}"]
    keys += [name for name in ("cte_rms",) if name in frame]
    return tuple(keys)


def _actuated(frame: Any, spec: ModelSpec | None) -> bool:
    """Runs where a rudder limit acted, or whose rudder position differs from the command."""
    from auvsmc.model.plant import PAPER_SPEC

    keys = (spec or PAPER_SPEC).input_keys
    last = keys[-1]
    if f"saturated_{last}" not in frame or f"hf_amplitude_{last}_act" not in frame:
        return False
    moved = (frame[f"hf_amplitude_{last}_act"] - frame[f"hf_amplitude_{last}"]).abs().gt(0).any()
    return bool(moved or frame[[f"saturated_{k}" for k in keys]].gt(0).any(axis=None))


def study_table(
    frame: Any,
    title: str,
    point_labels: list[str] | None = None,
    spec: ModelSpec | None = None,
) -> Table:
    """Per controller (and grid point of a sweep): runs, failure rate with its interval and
    the medians of a few metrics, a failed run counting as +inf."""
    from auvsmc.studies.report_text import fmt
    from auvsmc.studies.statistics import apply_policy

    table = Table(
        title=escape(title),
        caption="medians over all runs, a failed run counting as +∞ (ranks last); failed: "
        "share of runs not ok [95 % Wilson interval]; `auvsmc report` gives quantiles, "
        f"rankings and failure drivers; {time_note(spec)}",
    )
    per_point = point_labels is not None and len(point_labels) > 1
    if per_point:  # a sweep: one row per grid point and controller, never pooled
        table.add_column("grid point", overflow="fold")
    # The names and the failure cells stay on one line; the metric headers fold instead.
    table.add_column("controller", no_wrap=True)
    table.add_column("runs", justify="right")
    table.add_column("failed", justify="right", no_wrap=True)
    actuated = _actuated(frame, spec)
    shown_keys = _shown(spec, actuated, frame)
    for key in shown_keys:
        table.add_column(escape(header(key, actuated, spec)), justify="right", overflow="fold")
    keys = ["point", "controller"] if per_point else ["controller"]
    counted = apply_policy(frame, list(shown_keys), "last")
    for group_key, group in counted.groupby(keys, sort=per_point):
        cells = [fmt(group[name].median()) for name in shown_keys]
        labels = point_labels or []
        at: Any = group_key
        head = [labels[int(at[0])], str(at[1])] if per_point else [str(at[0])]
        shown = [*(escape(h) for h in head), str(len(group)), _failed_cell(group)]
        table.add_row(*shown, *cells)
    return table


def _failed_cell(group: Any) -> str:
    """The failure rate of a group of runs and its Wilson interval, in whole percent."""
    from auvsmc.studies.statistics import wilson_interval

    failed = int((group["status"] != "ok").sum())
    low, high = wilson_interval(failed, len(group))
    return f"{100 * failed / len(group):.0f} % [{100 * low:.0f}, {100 * high:.0f}]"


def failures_table(analysis: Any) -> Table:
    """The terminal failures of a report: runs, failure rate with its interval and the runs
    per stop reason, per controller (and grid point)."""
    fails = analysis.fails
    labels = analysis.definition.point_labels(short=True)
    per_point = len(labels) > 1
    table = Table(title="failures (95 % Wilson interval)")
    if per_point:
        table.add_column("grid point", overflow="fold")
    table.add_column("controller", overflow="fold")
    table.add_column("runs", justify="right")
    table.add_column("failed", justify="right")
    table.add_column("stop reasons", overflow="fold")
    reasons = [c for c in fails.columns[fails.columns.get_loc("runs") + 1 :] if c != "failed"]
    reasons = reasons[: reasons.index("failure_rate")]
    for _, row in fails.iterrows():
        stops = ", ".join(f"{int(row[r])} {r}" for r in reasons if row[r])
        head = [escape(labels[int(row["point"])])] if per_point else []
        rate = f"{100 * row['failure_rate']:.1f} % [{100 * row['ci_low']:.1f}, "
        rate += f"{100 * row['ci_high']:.1f}]"
        table.add_row(*head, escape(str(row["controller"])), str(row["runs"]), rate, stops)
    return table


def ranking_table(analysis: Any) -> Table:
    """The terminal ranking: each law's probability of being best per headline metric."""
    from auvsmc.studies.statistics import policy_text

    ranks = analysis.ranks
    labels = analysis.definition.point_labels(short=True)
    table = Table(
        title="probability of being best (lowest mean rank; paired bootstrap over the samples)",
        caption=policy_text(analysis.policy),
    )
    per_point = len(labels) > 1
    if per_point:
        table.add_column("grid point", overflow="fold")
    table.add_column("metric", overflow="fold")
    controllers = list(dict.fromkeys(ranks["controller"]))
    for ctrl in controllers:
        table.add_column(escape(ctrl), justify="right", overflow="fold")
    for (point, metric), group in ranks.groupby(["point", "metric"], sort=False):
        shares = dict(zip(group["controller"], group["p_best"], strict=True))
        cells = [f"{100 * shares[c]:.0f} %" if shares[c] == shares[c] else "–" for c in controllers]
        head = [escape(labels[int(point)])] if per_point else []
        table.add_row(*head, escape(str(metric)), *cells)
    return table
