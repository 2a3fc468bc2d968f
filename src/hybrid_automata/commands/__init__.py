"""Built-in ``hybrid`` sub-commands: validate, simulate, schema.

Each module has ``register(subparsers)`` and is registered as an entry point of the group
``hybrid_automata.commands`` in ``pyproject.toml``, like plug-in commands.
"""

from __future__ import annotations

__all__: list[str] = []
