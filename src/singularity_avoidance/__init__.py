"""Robot plug-in of ``hybrid_automata``: singularity avoidance in redundant planar robots.

Implements dos Santos et al., "Singularity Avoidance in Redundant Robots Using Hybrid
Automaton" (IEEE CCA 2006): Davies-method kinematics of planar serial chains closed by a 2PR
virtual chain, and the symbolic classification of kinematic states (choices of secondary
joints). Units are SI throughout: metres for lengths and prismatic displacements, radians for
angles.

Modules (import them directly; this package imports nothing heavy):

- :mod:`.chain` -- planar serial chain description and its ``robot:`` spec model;
- :mod:`.twists` -- planar normalized screws;
- :mod:`.kinematics` -- forward kinematics;
- :mod:`.davies` -- network matrix, primary/secondary split, ``solve_secondary`` (numpy: the
  readable reference and the tests' oracle);
- :mod:`.fast_kinematics` -- the same on Python floats for the simulation's hot path;
- :mod:`.symbolic` -- symbolic network matrix and canonical determinants;
- :mod:`.cache` -- cache of symbolic results;
- :mod:`.states` -- enumeration and classification of kinematic states, γ and α;
- :mod:`.quintic` -- quintic rest-to-rest polynomial;
- :mod:`.dynamics` -- flows, signals and resets of the automaton (memoised per point);
- :mod:`.switching` -- the switching rule's guards and invariants (paper's, or with an entry margin);
- :mod:`.avoidance` -- the automaton built from a case study;
- :mod:`.spec` -- reading the ``robot:`` and ``states:`` sections of a spec file;
- :mod:`.classify_command` -- the ``hybrid classify`` subcommand.
"""

from __future__ import annotations

__all__: list[str] = []
