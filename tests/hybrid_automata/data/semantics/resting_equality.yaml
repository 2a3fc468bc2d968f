# Two large signals that are equal up to rounding for the whole run: a = A sin^2(x) and
# b = A (1 - cos^2(x)), A = 1e3, x' = 1 (their difference flickers by ~1e-13). The guard's
# first atom rests on its boundary while the run waits for t >= 2: it must neither stop the
# integrator nor be missed (>= is closed: it holds). The invariant rests on the same boundary.
name: resting-equality
parameters: {A: 1.0e3}
variables: [x]
signals:
  a: A*sin(x)**2
  b: A*(1 - cos(x)**2)
locations:
  wait:
    flow: {x: 1}
    invariant: a >= b and b >= a
  done:
    flow: {x: 0}
edges:
  - {source: wait, target: done, guard: a >= b and t >= 2}
initial: {location: wait, state: {x: 0.5}}
simulation: {t_end: 2.5, rtol: 1.0e-10, atol: 1.0e-12}
