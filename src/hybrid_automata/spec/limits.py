"""Resource limits of spec loading: file size, YAML nesting depth and alias expansion.

They keep a hostile or broken spec from exhausting memory or the interpreter's stack
(e.g. a "billion laughs" alias bomb, a recursive alias ``&r [*r]`` or 2000 nested ``[``).
Each violation is a :class:`~hybrid_automata.errors.SpecError` ``file:line:col: ...`` (exit 2).
The limits are far above what a hand-written or generated spec needs; expression limits
(length, nesting depth) live with the expression language in
:mod:`hybrid_automata.expressions`.
"""

from __future__ import annotations

__all__ = ["MAX_SPEC_CHARS", "MAX_YAML_DEPTH", "MAX_YAML_NODES"]

#: Largest spec file read, in characters (5 million).
MAX_SPEC_CHARS = 5_000_000

#: Deepest nesting of YAML collections (mappings and lists) in one document.
MAX_YAML_DEPTH = 100

#: Most YAML nodes in one document, counting every alias as the size of the node it repeats
#: (so an alias bomb is stopped while composing, before anything is expanded).
MAX_YAML_NODES = 200_000
