# A 2x2 cell grid in the SpaceEx style: cells A (x <= 1, y <= 1), B (x >= 1, y <= 1),
# C (x <= 1, y >= 1), D (x >= 1, y >= 1); each shared wall has an == guard in both
# directions. The diagonal flow from (0.5, 0.5) passes exactly through the centre corner
# (1, 1) at t = 0.5: both walls are reached at once. Each wall is crossed once (no chatter),
# and the run ends in D (never blocked at the corner).
name: cell-grid
variables: [x, y]
locations:
  A: {flow: {x: 1, y: 1}, invariant: x <= 1 and y <= 1}
  B: {flow: {x: 1, y: 1}, invariant: x >= 1 and y <= 1}
  C: {flow: {x: 1, y: 1}, invariant: x <= 1 and y >= 1}
  D: {flow: {x: 1, y: 1}, invariant: x >= 1 and y >= 1}
edges:
  - {source: A, target: B, guard: x == 1}
  - {source: B, target: A, guard: x == 1}
  - {source: A, target: C, guard: y == 1}
  - {source: C, target: A, guard: y == 1}
  - {source: B, target: D, guard: y == 1}
  - {source: D, target: B, guard: y == 1}
  - {source: C, target: D, guard: x == 1}
  - {source: D, target: C, guard: x == 1}
initial: {location: A, state: {x: 0.5, y: 0.5}}
simulation: {t_end: 2, rtol: 1.0e-10, atol: 1.0e-12}
