"""Verification reports: the JSON contract and a readable text form.

The JSON is ``{"properties": [{"name", "holds", "examples", "counterexample", "reproduce",
...}], ...}`` where ``counterexample`` is ``null`` or ``{"parameters": {...}, "initial":
{...}, "t": float, "location": str, ...}``; extra keys (``kind``, ``shrinks``, the
violation's ``value``, ``message`` and ``state``; top-level ``spec``, ``seed``,
``examples_requested``, ``holds``, ``failed_units`` when a unit kept failing) may be added,
never removed. Nothing in it depends on the
number of jobs or on wall-clock time, so equal seeds give byte-identical reports.
"""

from __future__ import annotations

import json
from typing import Any

from ..io import atomic_write_text, json_safe
from .campaign import CampaignResult

__all__ = ["report_dict", "report_json", "report_text", "write_report"]


def report_dict(result: CampaignResult) -> dict[str, Any]:
    """The JSON contract as plain data."""
    out: dict[str, Any] = {
        "spec": result.spec_path,
        "seed": result.seed,
        "examples_requested": result.examples,
        "holds": result.holds,
        "properties": [v.to_dict() for v in result.verdicts],
    }
    if result.failures:
        out["failed_units"] = [f.to_dict() for f in result.failures]
    return out


def report_json(result: CampaignResult, indent: int | None = 2) -> str:
    return json.dumps(json_safe(report_dict(result)), indent=indent, allow_nan=False)


def write_report(result: CampaignResult, path: str) -> None:
    """Write the JSON report to ``path`` atomically (``-``: standard output)."""
    text = report_json(result) + "\n"
    if path == "-":
        print(text, end="")
    else:
        atomic_write_text(path, text)


def _num(v: Any) -> str:
    return f"{v:.9g}" if isinstance(v, float) else str(v)


def report_text(result: CampaignResult) -> str:
    """A readable summary: one block per property, counterexamples with their reproduction,
    and the campaign's simulations and wall time (:class:`~.campaign.CampaignResult`; the
    JSON report leaves them out: they depend on the executor and the machine)."""
    lines = [f"verify {result.spec_path}  (seed {result.seed}, "
             f"up to {result.examples} examples per property)"]
    width = max((len(v.name) for v in result.verdicts), default=0)
    for v in result.verdicts:
        mark = "holds  " if v.holds else "REFUTED"
        extra = "" if v.holds else f", shrunk in {v.shrinks} runs"
        lines.append(f"  {mark} {v.name:<{width}}  [{v.kind}]  {v.examples} examples{extra}")
        cx = v.result.counterexample if v.result is not None else None
        if cx is not None:
            values = {**cx.parameters, **cx.initial, **cx.plugin}
            shown = ", ".join(f"{k}={_num(x)}" for k, x in values.items()) or "(no varied values)"
            viol = cx.violation
            lines.append(f"          counterexample: {shown}")
            lines.append(f"          violation: {viol.message}")
            lines.append(f"          reproduce: {v.reproduce}")
    n_bad = sum(not v.holds for v in result.verdicts)
    for f in result.failures:
        lines.append(f"  FAILED  unit (batch {f.batch}): {f.error}")
    lines.append(f"{len(result.verdicts) - n_bad} of {len(result.verdicts)} properties hold"
                 + (f"; {n_bad} refuted" if n_bad else "")
                 + (f"; {len(result.failures)} unit(s) failed, their examples are not checked"
                    if result.failures else ""))
    if result.simulations and result.wall_time_s > 0:
        lines.append(f"{result.simulations} simulations in {result.wall_time_s:.2f} s "
                     f"({result.simulations / result.wall_time_s:.1f} per second)")
    return "\n".join(lines)
