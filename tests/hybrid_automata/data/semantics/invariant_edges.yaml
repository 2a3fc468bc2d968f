# Four cells whose edges have no guard: the invariants alone decide (as in SpaceEx models,
# where a transition may fire anywhere in its guard and the target invariant must hold).
# An edge is enabled only if the target's invariant holds at the reset state, so the run
# stays in A until the flow reaches the wall x = 1, then moves to B, then to D at y = 1.
name: invariant-edges
variables: [x, y]
locations:
  A: {flow: {x: 1, y: 0.5}, invariant: x <= 1 and y <= 1}
  B: {flow: {x: 1, y: 0.5}, invariant: x >= 1 and y <= 1}
  C: {flow: {x: 1, y: 0.5}, invariant: x <= 1 and y >= 1}
  D: {flow: {x: 1, y: 0.5}, invariant: x >= 1 and y >= 1}
edges:
  - {source: A, target: B}
  - {source: A, target: C}
  - {source: A, target: D}
  - {source: B, target: A}
  - {source: B, target: C}
  - {source: B, target: D}
  - {source: C, target: A}
  - {source: C, target: B}
  - {source: C, target: D}
  - {source: D, target: A}
  - {source: D, target: B}
  - {source: D, target: C}
initial: {location: A, state: {x: 0.5, y: 0.5}}
simulation: {t_end: 2, rtol: 1.0e-10, atol: 1.0e-12}
