"""The benchmark's results as tables (text or markdown), JSON and a per-episode CSV.

Every cell of a metric column is the same aggregate: the IQM over the successful episodes with
its 95 % interval, ``value [lo, hi]``; the success column is the rate with its Wilson interval;
a probability of improvement is ``p [lo, hi]`` (:mod:`.stats`).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

from tetherfly.benchmark.metrics import METRICS_BY_KEY

#: The metric columns of the tables, in order (every key of ``METRICS`` is in the JSON).
TABLE_METRICS = (
    "cycles_per_min",
    "altitude_rms_error_m",
    "altitude_max_drop_m",
    "tension_p95_n",
    "tension_peak_n",
    "tether_length_max_m",
    "roll_rms_deg",
    "aileron_rms_deg",
    "thrust_energy_per_cycle_j",
    "turn_point_spread_m",
    "crossings_per_cycle",
    "twist_net_turns",
    "twist_max_abs_turns",
)
#: The probabilities of improvement shown in the comparison tables.
IMPROVEMENT_METRICS = (
    "success",
    "altitude_rms_error_m",
    "altitude_max_drop_m",
    "tension_p95_n",
    "thrust_energy_per_cycle_j",
    "crossings_per_cycle",
    "twist_max_abs_turns",
)


def _finite(x: Any) -> bool:
    return x is not None and not (isinstance(x, float) and not math.isfinite(x))


def format_cell(value: Any, fmt: str) -> str:
    """One value: ``fmt`` of it, "-" for None or a non-finite number."""
    return fmt.format(value) if _finite(value) else "-"


def format_interval(point: Any, ci: Any, fmt: str) -> str:
    """``point [lo, hi]`` ("-" without a point)."""
    if not _finite(point):
        return "-"
    lo, hi = ci if ci is not None else (None, None)
    if not (_finite(lo) and _finite(hi)):
        return fmt.format(point)
    return f"{fmt.format(point)} [{fmt.format(lo)}, {fmt.format(hi)}]"


def format_success(row: dict[str, Any]) -> str:
    """``rate [lo, hi]`` in percent, with the counts."""
    if not row.get("episodes"):
        return "-"
    lo, hi = row["success_ci"]
    return (
        f"{100 * row['success_rate']:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}] "
        f"({row['successes']}/{row['episodes']})"
    )


#: The metric columns of a landing task's tables (``LANDING_METRICS``, over every episode where
#: defined).
LANDING_TABLE_METRICS = (
    "lateral_error_m",
    "longitudinal_error_m",
    "sink_speed_m_s",
    "relative_speed_m_s",
    "touchdown_roll_rad",
    "touchdown_heading_error_rad",
    "approach_tension_p95_n",
    "approach_tension_max_n",
    "time_to_land_s",
)


def metric_cell(row: dict[str, Any], key: str) -> str:
    """The IQM cell of metric ``key`` in a summary row (a landing metric from its
    ``landing_metrics``)."""
    stat = row.get("landing_metrics", {}).get(key) or row["metrics"][key]
    return format_interval(stat["iqm"], stat["ci"], METRICS_BY_KEY[key].fmt)


def _header(key: str) -> str:
    return METRICS_BY_KEY[key].header


def _columns(results: dict[str, Any], metrics: tuple[str, ...]) -> tuple[str, ...]:
    """The landing columns for a landing task's results given the default columns."""
    lands = "landing_metrics" in results["total"]
    return LANDING_TABLE_METRICS if lands and metrics == TABLE_METRICS else metrics


def table_rows(results: dict[str, Any], metrics: tuple[str, ...] = TABLE_METRICS) -> list[list]:
    """The cells of one policy's table: a header, one row per scenario, the total."""
    metrics = _columns(results, metrics)
    out = [["scenario", "success", *(_header(k) for k in metrics)]]
    for row in [*results["scenarios"], results["total"]]:
        out.append([row["scenario"], format_success(row), *(metric_cell(row, k) for k in metrics)])
    return out


def _render(rows: list[list[str]], markdown: bool) -> str:
    if markdown:
        lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
        return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows[1:]])
    widths = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows)


def format_table(results: dict[str, Any], markdown: bool = False) -> str:
    """One policy's results as a text (or markdown) table."""
    return _render(table_rows(results), markdown)


def comparison_rows(
    comparison: dict[str, Any], metrics: tuple[str, ...] = TABLE_METRICS
) -> list[list[str]]:
    """One row per policy: its totals over the suite."""
    first = next(iter(comparison["policies"].values()), None)
    metrics = _columns(first, metrics) if first is not None else metrics
    out = [["policy", "runs", "success", *(_header(k) for k in metrics)]]
    for label, res in comparison["policies"].items():
        total = res["total"]
        out.append(
            [
                label,
                str(len(res["runs"])),
                format_success(total),
                *(metric_cell(total, k) for k in metrics),
            ]
        )
    return out


def improvement_rows(
    comparison: dict[str, Any], metrics: tuple[str, ...] = IMPROVEMENT_METRICS
) -> list[list[str]]:
    """One row per policy: the probability that its episode beats the reference's."""
    heads = ["success" if k == "success" else _header(k) for k in metrics]
    out = [[f"P(better than {comparison['reference']})", *heads]]
    for label, imp in comparison["improvement"].items():
        out.append(
            [label, *(format_interval(imp[k]["p"], imp[k]["ci"], "{:.2f}") for k in metrics)]
        )
    return out


def format_comparison(comparison: dict[str, Any], markdown: bool = False) -> str:
    """The totals of every policy, the probabilities of improvement, then each policy's table
    per scenario."""
    parts = [_render(comparison_rows(comparison), markdown)]
    if comparison["improvement"]:
        parts.append(_render(improvement_rows(comparison), markdown))
    for label, res in comparison["policies"].items():
        parts.append(f"{label}:\n" + format_table(res, markdown))
    return "\n\n".join(parts)


def _without_logs(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _without_logs(v) for k, v in x.items() if k != "logs"}
    return x


def write_results(results: dict[str, Any], out: str | Path) -> list[Path]:
    """Writes ``out`` (JSON, without the logs) and the per-episode CSV next to it (with a
    ``policy`` column for a comparison)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w") as f:
        json.dump(_json_safe(_without_logs(results)), f, indent=2)
    if "policies" in results:
        eps = [
            {"policy": label, **e}
            for label, res in results["policies"].items()
            for e in res["episodes"]
        ]
    else:
        eps = [{"policy": results["policy"], **e} for e in results["episodes"]]
    csv_path = out.with_suffix(".csv")
    with open(csv_path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(eps[0]) if eps else ["policy"])
        writer.writeheader()
        writer.writerows(eps)
    return [out, csv_path]


def _json_safe(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


#: The columns of the README's benchmark table.
README_METRICS = (
    "cycles_per_min",
    "altitude_rms_error_m",
    "altitude_max_drop_m",
    "tension_p95_n",
    "tether_length_max_m",
    "crossings_per_cycle",
    "twist_net_turns",
)


def readme_table(comparisons: dict[str, dict[str, Any]]) -> str:
    """The README's table: one markdown row per suite and policy, the success with its Wilson
    interval, the IQMs with their intervals and the probability of improvement over the
    reference on success (``P(success better)``: an episode of the policy succeeds where one of
    the reference fails, ties counting one half), from :func:`compare` results keyed by
    suite."""
    head = ["suite", "policy", "success", *(_header(k) for k in README_METRICS)]
    head.append("P(success better)")
    rows = [head]
    for suite, comparison in comparisons.items():
        for label, res in comparison["policies"].items():
            imp = comparison["improvement"].get(label)
            p = format_interval(imp["success"]["p"], imp["success"]["ci"], "{:.2f}") if imp else "-"
            rows.append(
                [
                    suite,
                    label,
                    format_success(res["total"]),
                    *(metric_cell(res["total"], k) for k in README_METRICS),
                    p,
                ]
            )
    versions = sorted({c["protocol"]["version"] for c in comparisons.values()})
    return _render(rows, markdown=True) + f"\n\nProtocol {', '.join(versions)}.\n"
