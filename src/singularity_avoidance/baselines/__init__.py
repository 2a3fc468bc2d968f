"""Baselines for the singularity-avoidance case study, on the same task and posture.

- :mod:`.jacobian` -- end-effector Jacobian from the Davies network matrix, manipulability;
- :mod:`.resolvers` -- fixed state, damped least squares, pseudoinverse rate resolvers;
- :mod:`.model` -- a baseline as a one-location hybrid automaton (the CLIK loop);
- :mod:`.metrics` -- the comparison's figures of merit for any run;
- :mod:`.compare` -- runs the hybrid method and the baselines of one or more specs;
- :mod:`.report` -- Markdown and JSON table, comparison figure;
- :mod:`.command` -- the ``hybrid compare`` subcommand.

See ``docs/baselines.md``.
"""

from __future__ import annotations

__all__: list[str] = []
