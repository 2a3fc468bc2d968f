"""A flat automaton -> SpaceEx model (``.xml``) and configuration (``.cfg``).

The automaton becomes one base component (variables: ``real any`` params, parameters:
``real const`` params, labels: ``label`` params) bound once by a network component, the
system, which gives the parameters their values. Urgent edges (the project's default) are
written ``asap="true"``; forced edges are plain SpaceEx ("may") transitions. Edges are written
in firing order (priority, then declaration), so that re-importing preserves the order.

Not expressible in SpaceEx, reported by :class:`ExportError` naming the element: plug-in
callables (flows, resets, algebraic variables, signals, inputs), algebraic variables, use of the
time ``t`` (SpaceEx has no global time: add a clock variable), disjunctions and ``!=`` in
invariants and guards, functions other than sin, cos, tan, exp, sqrt, log.
"""

from __future__ import annotations

import ast
import re
from xml.sax.saxutils import escape, quoteattr

from ..errors import ModelError
from ..expressions import And, Atom, Condition
from ..model import CallableFlow, CallableReset, HybridAutomaton
from ..simulate import SimulationOptions

__all__ = ["ExportError", "export_cfg", "export_xml"]

#: Functions SpaceEx's expression parser reads.
SPACEEX_FUNCTIONS = frozenset({"sin", "cos", "tan", "exp", "sqrt", "log"})

_BIN = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "^"}
_CMP = {ast.LtE: "<=", ast.GtE: ">=", ast.Lt: "<", ast.Gt: ">", ast.Eq: "=="}


class ExportError(ModelError):
    """The automaton uses a construct SpaceEx cannot express."""


def _spaceex(text: str, where: str) -> str:
    """Expression-language text -> SpaceEx text (``**`` -> ``^``, parenthesised)."""
    tree = ast.parse(text.strip(), mode="eval").body

    def walk(node: ast.AST) -> str:
        if isinstance(node, ast.Constant):
            return repr(node.value)
        if isinstance(node, ast.Name):
            if node.id == "t":
                raise ExportError(
                    f"{where}: uses the time t, which SpaceEx does not have (add a clock "
                    "variable with derivative 1)"
                )
            if node.id == "pi":
                return "3.141592653589793"
            return node.id
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            sign = "-" if isinstance(node.op, ast.USub) else ""
            return (
                f"{sign}({walk(node.operand)})"
                if not isinstance(node.operand, ast.Name | ast.Constant)
                else f"{sign}{walk(node.operand)}"
            )
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            return f"({walk(node.left)} {_BIN[type(node.op)]} {walk(node.right)})"
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            if node.func.id not in SPACEEX_FUNCTIONS:
                raise ExportError(
                    f"{where}: the function {node.func.id}() has no SpaceEx counterpart "
                    f"(SpaceEx functions: {', '.join(sorted(SPACEEX_FUNCTIONS))})"
                )
            return f"{node.func.id}({', '.join(walk(a) for a in node.args)})"
        if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _CMP:
            return f"{walk(node.left)} {_CMP[type(node.ops[0])]} {walk(node.comparators[0])}"
        raise ExportError(f"{where}: {ast.unparse(node)!r} cannot be written in SpaceEx")

    out = walk(tree)
    return out[1:-1] if out.startswith("(") and out.endswith(")") and _balanced(out[1:-1]) else out


def _balanced(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += ch == "("
        depth -= ch == ")"
        if depth < 0:
            return False
    return depth == 0


def _atom(a: Atom, where: str) -> str:
    if a.kind == "ne":
        raise ExportError(f"{where}: {a.text!r}: SpaceEx conditions cannot say '!='")
    if a.text.startswith("not ") or (a.kind == "eq" and "==" not in a.text):
        op = {"ge": ">=", "gt": ">", "eq": "=="}[a.kind]
        return f"{_spaceex(a.s.text, where)} {op} 0"
    return _spaceex(a.text, where)


def _condition(c: Condition, where: str) -> str:
    if isinstance(c, Atom):
        return _atom(c, where)
    if isinstance(c, And):
        if not c.children:
            return "true"
        return " & ".join(_condition(x, where) for x in c.children)
    if not c.children:
        return "false"
    raise ExportError(
        f"{where}: a disjunction ('or') cannot be written in a SpaceEx invariant or guard "
        "(split the edge, or the location)"
    )


def _ident(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name) or "model"


def export_xml(m: HybridAutomaton, options: SimulationOptions | None = None) -> str:
    """The SpaceEx model of ``m`` (see the module docstring)."""
    options = options or SimulationOptions()
    if m.inputs:
        raise ExportError(
            f"automaton {m.name!r}: inputs w(t) cannot be written in SpaceEx (model them "
            "as variables with a clock)"
        )
    if m.signals:
        raise ExportError(f"automaton {m.name!r}: signals are plug-in callables; SpaceEx cannot express them")
    sysid = _ident(m.name)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<sspaceex xmlns="http://www-verimag.imag.fr/xml-namespaces/sspaceex" version="0.2" math="SpaceEx">',
        f'  <component id="{sysid}_template">',
    ]
    for v in m.variables:
        lines.append(f'    <param name="{v}" type="real" local="false" d1="1" d2="1" dynamics="any" />')
    for p in m.parameters:
        lines.append(f'    <param name="{p}" type="real" local="false" d1="1" d2="1" dynamics="const" />')
    for lab in m.labels:
        lines.append(f'    <param name="{lab}" type="label" local="false" />')
    ids = {loc.name: str(i + 1) for i, loc in enumerate(m.locations)}
    for loc in m.locations:
        where = f"location {loc.name!r}"
        if isinstance(loc.flow, CallableFlow):
            raise ExportError(f"{where}: a plug-in flow cannot be written in SpaceEx")
        if loc.algebraic_names:
            raise ExportError(f"{where}: algebraic variables cannot be written in SpaceEx (substitute them)")
        if loc.urgent:
            flow = "false"
        else:
            flow = " &amp; ".join(
                f"{v}' == {escape(_spaceex(e.text, f'{where} flow {v!r}'))}" for v, e in loc.flow.items()
            )
        inv = escape(_condition(loc.invariant, f"{where} invariant"))
        lines.append(f'    <location id="{ids[loc.name]}" name={quoteattr(loc.name)}>')
        if inv != "true":
            lines.append(f"      <invariant>{inv}</invariant>")
        lines.append(f"      <flow>{flow}</flow>")
        lines.append("    </location>")
    order = sorted(range(len(m.edges)), key=lambda i: (m.edges[i].priority, i))
    for i in order:
        e = m.edges[i]
        where = f"edge {i} ({e.source} -> {e.target})"
        if isinstance(e.reset, CallableReset):
            raise ExportError(f"{where}: a plug-in reset cannot be written in SpaceEx")
        asap = (e.urgency or options.transitions) == "urgent"
        attrs = f'source="{ids[e.source]}" target="{ids[e.target]}"' + (' asap="true"' if asap else "")
        lines.append(f"    <transition {attrs}>")
        if e.label is not None:
            lines.append(f"      <label>{e.label}</label>")
        guard = _condition(e.guard, f"{where} guard")
        if guard != "true":
            lines.append(f"      <guard>{escape(guard)}</guard>")
        if e.reset:
            assign = " & ".join(
                f"{v} := {_spaceex(x.text, f'{where} reset {v!r}')}" for v, x in e.reset.items()
            )
            lines.append(f"      <assignment>{escape(assign)}</assignment>")
        lines.append("    </transition>")
    lines.append("  </component>")
    lines.append(f'  <component id="{sysid}">')
    for v in m.variables:
        lines.append(
            f'    <param name="{v}" type="real" local="false" d1="1" d2="1" dynamics="any" '
            'controlled="true" />'
        )
    for lab in m.labels:
        lines.append(f'    <param name="{lab}" type="label" local="false" />')
    lines.append(f'    <bind component="{sysid}_template" as="{sysid}_1">')
    for v in (*m.variables, *m.labels):
        lines.append(f'      <map key="{v}">{v}</map>')
    for p, value in m.parameters.items():
        lines.append(f'      <map key="{p}">{value!r}</map>')
    lines.append("    </bind>")
    lines.append("  </component>")
    lines.append("</sspaceex>")
    return "\n".join(lines) + "\n"


def export_cfg(m: HybridAutomaton, options: SimulationOptions | None = None) -> str:
    """The SpaceEx configuration of ``m``: its initial point (or box), horizon and tolerances."""
    options = options or SimulationOptions()
    sysid = _ident(m.name)
    box = m.initial_set.box if m.initial_set is not None else {}
    parts = []
    for v in m.variables:
        if v in box and box[v][0] < box[v][1]:
            parts.append(f"{box[v][0]!r} <= {v} <= {box[v][1]!r}")
        else:
            parts.append(f"{v} == {float(m.initial_state[v])!r}")
    parts.append(f"loc({sysid}_1) == {m.initial_location}")
    return (
        "\n".join(
            [
                "# SpaceEx configuration written by hybrid export spaceex",
                f'system = "{sysid}"',
                f'initially = "{" & ".join(parts)}"',
                'scenario = "supp"',
                'directions = "oct"',
                f"sampling-time = {max((options.t_end - options.t0) / 1000, 1e-6)!r}",
                f"time-horizon = {options.t_end!r}",
                "iter-max = -1",
                f'output-variables = "{", ".join(m.variables)}"',
                'output-format = "GEN"',
                f"rel-err = {options.rtol!r}",
                f"abs-err = {options.atol!r}",
            ]
        )
        + "\n"
    )
