"""Property-based verification: a spec's ``verify`` section checked over ranges of
parameters and initial values with hypothesis, with shrunk counterexamples.

>>> from hybrid_automata.verify import load_plan, run_campaign, report_json  # doctest: +SKIP
>>> plan = load_plan("specs/bouncing_ball.yaml")                             # doctest: +SKIP
>>> result = run_campaign(plan, examples=30, seed=1, jobs=2)                 # doctest: +SKIP
>>> [v.holds for v in result.verdicts]                                       # doctest: +SKIP

Modules: :mod:`.section` (the ``verify:`` schema), :mod:`.properties` and :mod:`.temporal`
(checking one run), :mod:`.stl` (STL formulas), :mod:`.robustness` (their semantics),
:mod:`.sampling` (a run's sample grid and signals, shared by its properties), :mod:`.search`
(hypothesis search and shrinking), :mod:`.falsify` (robustness-guided search),
:mod:`.campaign` (work units, parallel runs), :mod:`.dask_backend` (units on Dask),
:mod:`.report` (JSON and text reports). See ``docs/verification.md``.
"""

from __future__ import annotations

from .campaign import (
    CampaignResult,
    Plan,
    PropertyVerdict,
    WorkUnit,
    automaton_namespace,
    load_plan,
    make_units,
    merge_results,
    run_campaign,
    run_unit,
)
from .properties import (
    AlwaysProperty,
    ContinuousProperty,
    EventuallyProperty,
    InvariantsProperty,
    MaxJumpsProperty,
    Property,
    PropertyResult,
    StlProperty,
    TerminationProperty,
    Violation,
    build_property,
    build_stl_property,
    evaluate_constants,
    robustness,
)
from .report import report_dict, report_json, report_text, write_report
from .robustness import Evaluation, evaluate
from .runs import AutomatonBuilder, SpecBuilder, run_example
from .sampling import RunSignals, SampleGrid, SignalTable
from .search import Counterexample, SearchResult, reproduce_command, search_property, strategy_for
from .section import Choices, PropertySpec, Range, Varied, VerifySection, check_names, parse_verify_section
from .stl import Formula, StlSyntaxError, parse_stl

__all__ = [
    "AlwaysProperty",
    "AutomatonBuilder",
    "CampaignResult",
    "Choices",
    "ContinuousProperty",
    "Counterexample",
    "Evaluation",
    "EventuallyProperty",
    "Formula",
    "InvariantsProperty",
    "MaxJumpsProperty",
    "Plan",
    "Property",
    "PropertyResult",
    "PropertySpec",
    "PropertyVerdict",
    "Range",
    "RunSignals",
    "SampleGrid",
    "SearchResult",
    "SignalTable",
    "SpecBuilder",
    "StlProperty",
    "StlSyntaxError",
    "TerminationProperty",
    "Varied",
    "VerifySection",
    "Violation",
    "WorkUnit",
    "automaton_namespace",
    "build_property",
    "build_stl_property",
    "check_names",
    "evaluate",
    "evaluate_constants",
    "load_plan",
    "make_units",
    "merge_results",
    "parse_stl",
    "parse_verify_section",
    "report_dict",
    "report_json",
    "report_text",
    "reproduce_command",
    "robustness",
    "run_campaign",
    "run_example",
    "run_unit",
    "search_property",
    "strategy_for",
    "write_report",
]
