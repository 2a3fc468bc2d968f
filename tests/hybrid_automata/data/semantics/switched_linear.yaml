# Two stable linear flows switched by quadrant: A while x1*x2 <= 0, B while x1*x2 >= 0.
# The switched system is unstable (|x2| reaches ~1e3 by t = 5): a fixed absolute event band
# is far below what the crossing points can be located to, so the band must scale.
name: switched-linear
parameters: {d: 0.5, k: 10}
variables: [x1, x2]
locations:
  A:
    flow: {x1: -d*x1 + x2, x2: -k*x1 - d*x2}
    invariant: x1*x2 <= 0
  B:
    flow: {x1: -d*x1 + k*x2, x2: -x1 - d*x2}
    invariant: x1*x2 >= 0
edges:
  - {source: A, target: B, guard: x1*x2 > 0}
  - {source: B, target: A, guard: x1*x2 < 0}
initial: {location: A, state: {x1: 0.5, x2: 0.1}}
simulation: {t_end: 5, rtol: 1.0e-9, atol: 1.0e-12}
