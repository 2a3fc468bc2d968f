# A 2x2 cell grid whose edges lead to the neighbouring cells only, with guards that describe
# the target cell (closed sets). The diagonal flow from (0.5, 0.5) passes exactly through the
# corner (1, 1) at t = 0.5, where both guards out of A hold at the instant although each is
# being left just after. Closed guards hold there: the run goes on through B into D and is
# never blocked at the corner.
name: corner
variables: [x, y]
locations:
  A: {flow: {x: 1, y: 1}, invariant: x <= 1 and y <= 1}
  B: {flow: {x: 1, y: 1}, invariant: x >= 1 and y <= 1}
  C: {flow: {x: 1, y: 1}, invariant: x <= 1 and y >= 1}
  D: {flow: {x: 1, y: 1}, invariant: x >= 1 and y >= 1}
edges:
  - {source: A, target: B, guard: x >= 1 and y <= 1}
  - {source: A, target: C, guard: x <= 1 and y >= 1}
  - {source: B, target: A, guard: x <= 1 and y <= 1}
  - {source: B, target: D, guard: x >= 1 and y >= 1}
  - {source: C, target: A, guard: x <= 1 and y <= 1}
  - {source: C, target: D, guard: x >= 1 and y >= 1}
  - {source: D, target: B, guard: x >= 1 and y <= 1}
  - {source: D, target: C, guard: x <= 1 and y >= 1}
initial: {location: A, state: {x: 0.5, y: 0.5}}
simulation: {t_end: 2, rtol: 1.0e-10, atol: 1.0e-12}
