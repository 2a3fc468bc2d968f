"""Cache of symbolic classification results: in memory and on disk (JSON).

An entry holds, for every secondary set of one chain, the canonical determinant, the joints
it depends on and whether it is identically zero. The key is a SHA-256 of the chain's
geometry (joint types, offsets and their symbols, axes, end-effector offset), the sympy
version and :data:`CACHE_FORMAT`; the initial posture is not part of it.

Expressions are stored as JSON trees (``["Add", ...]``, ``["sym", "q1"]``,
``["rat", "5", "2"]``) and rebuilt from an allow-list of sympy classes: reading a cache file
never evaluates code. Files are written atomically (temporary file + :func:`os.replace`).

The directory is ``$SINGULARITY_AVOIDANCE_CACHE_DIR`` when set, else
``$XDG_CACHE_HOME/singularity_avoidance`` (default ``~/.cache/singularity_avoidance``).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path
from typing import Any, ClassVar

import sympy as sp

from hybrid_automata.io import atomic_write_text
from singularity_avoidance.chain import PlanarChain

__all__ = [
    "CACHE_FORMAT",
    "CacheEntry",
    "DeterminantCache",
    "chain_key",
    "default_cache_dir",
    "expr_from_tree",
    "expr_to_tree",
]

CACHE_FORMAT = 1

#: One cached row: secondary names → (determinant, depends_on, identically zero).
CacheEntry = dict[tuple[str, ...], tuple[sp.Expr, tuple[str, ...], bool]]

_FUNCTIONS: dict[str, Any] = {
    "Add": sp.Add,
    "Mul": sp.Mul,
    "Pow": sp.Pow,
    "sin": sp.sin,
    "cos": sp.cos,
}


def default_cache_dir() -> Path:
    """Directory of the on-disk cache (see the module docstring)."""
    env = os.environ.get("SINGULARITY_AVOIDANCE_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "singularity_avoidance"


def expr_to_tree(expr: sp.Basic) -> Any:
    """JSON-compatible tree of a sympy expression (symbols, rationals, +, ×, ^, sin, cos)."""
    if isinstance(expr, sp.Symbol):
        return ["sym", expr.name]
    if isinstance(expr, sp.Integer):
        return ["int", str(int(expr))]
    if isinstance(expr, sp.Rational):
        return ["rat", str(expr.p), str(expr.q)]
    name = type(expr).__name__
    if name in _FUNCTIONS:
        return [name, *(expr_to_tree(a) for a in expr.args)]
    raise TypeError(f"cannot cache expression node {name}: {expr}")


def expr_from_tree(tree: Any) -> sp.Expr:
    """Inverse of :func:`expr_to_tree` (symbols are rebuilt real)."""
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise ValueError(f"malformed expression tree: {tree!r}")
    head, *args = tree
    if head == "sym":
        return sp.Symbol(str(args[0]), real=True)
    if head == "int":
        return sp.Integer(int(args[0]))
    if head == "rat":
        return sp.Rational(int(args[0]), int(args[1]))
    if head in _FUNCTIONS:
        return _FUNCTIONS[head](*(expr_from_tree(a) for a in args))
    raise ValueError(f"unknown expression node {head!r}")


def chain_key(chain: PlanarChain) -> str:
    """Cache key of the chain's geometry (hex SHA-256)."""
    description = {
        "format": CACHE_FORMAT,
        "sympy": sp.__version__,
        "joints": [
            [
                j.name,
                j.type,
                [repr(c) for c in j.offset],
                list(j.offset_symbols),
                None if j.axis_given is None else [repr(c) for c in j.axis_given],
            ]
            for j in chain.joints
        ],
        "end_effector": [[repr(c) for c in chain.end_effector_offset], list(chain.end_effector_symbols)],
    }
    text = json.dumps(description, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


class DeterminantCache:
    """Two-level cache (process memory, then ``directory``) of :data:`CacheEntry` rows.

    ``directory=None`` uses :func:`default_cache_dir`; ``disk=False`` keeps memory only.
    A corrupt or foreign cache file is ignored (and overwritten on the next store).
    """

    _memory: ClassVar[dict[str, CacheEntry]] = {}

    def __init__(self, directory: Path | None = None, *, disk: bool = True, memory: bool = True) -> None:
        self.directory = directory if directory is not None else default_cache_dir()
        self.disk = disk
        self.memory = memory

    @classmethod
    def clear_memory(cls) -> None:
        """Forget every in-memory entry (of all instances)."""
        cls._memory.clear()

    def path(self, key: str) -> Path:
        """File of the entry ``key``."""
        return self.directory / f"determinants-{key[:32]}.json"

    def get(self, chain: PlanarChain) -> CacheEntry | None:
        """The cached rows of ``chain``, or ``None``."""
        key = chain_key(chain)
        if self.memory and key in self._memory:
            return self._memory[key]
        if not self.disk:
            return None
        try:
            data = json.loads(self.path(key).read_text(encoding="utf-8"))
            if data.get("key") != key:
                return None
            entry: CacheEntry = {
                tuple(row["secondary"]): (
                    expr_from_tree(row["determinant"]),
                    tuple(row["depends_on"]),
                    bool(row["zero"]),
                )
                for row in data["rows"]
            }
        except (OSError, ValueError, KeyError, TypeError):
            return None
        if self.memory:
            self._memory[key] = entry
        return entry

    def put(self, chain: PlanarChain, entry: CacheEntry) -> None:
        """Store the rows of ``chain``; disk errors are ignored (the cache is optional)."""
        key = chain_key(chain)
        if self.memory:
            self._memory[key] = dict(entry)
        if not self.disk:
            return
        rows = [
            {"secondary": list(sec), "determinant": expr_to_tree(det), "depends_on": list(dep), "zero": zero}
            for sec, (det, dep, zero) in entry.items()
        ]
        with contextlib.suppress(OSError):
            atomic_write_text(self.path(key), json.dumps({"key": key, "rows": rows}))
