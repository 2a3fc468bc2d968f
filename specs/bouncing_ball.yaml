# A ball dropped from 1 m that loses 20 % of its speed at each impact.
#
#   x' = v, v' = -g  while x >= 0;  at x <= 0 with v < 0:  v := -e*v
#
# The impact times accumulate at the Zeno time 9*t1 = 4.0637 s (t1 = sqrt(2 h0/g)), so the
# run ends with the termination cause `zeno` long before t_end.
#   hybrid simulate specs/bouncing_ball.yaml --plot ball.png
#   hybrid simulate specs/bouncing_ball.yaml --set e=0.5 --json -
name: bouncing-ball
parameters: {g: 9.81, e: 0.8}
variables: [x, v]
labels: [bounce]
locations:
  fall:
    flow: {x: v, v: -g}
    invariant: x >= 0
edges:
  - {source: fall, target: fall, label: bounce, guard: "x <= 0 and v < 0", reset: {v: -e*v}}
initial: {location: fall, state: {x: 1.0, v: 0.0}}
simulation: {t_end: 10, rtol: 1.0e-10, atol: 1.0e-12}

# `hybrid verify specs/bouncing_ball.yaml` (see docs/verification.md): e and the drop height
# x are drawn from the ranges below; E0 is the initial energy of each run.
verify:
  examples: 30
  seed: 0
  vary:
    parameters: {e: [0.5, 0.95]}
    initial: {x: [0.5, 3.0]}
  constants: {E0: "0.5*v**2 + g*x"}
  properties:
    - name: energy never grows
      always: "0.5*v**2 + g*x <= E0 + 1e-6"
    - name: invariant x >= 0
      invariants: true
    - name: position is continuous
      continuous: [x]
    - name: ends by zeno or t_end
      termination: [zeno, t_end]
    # False over part of the range: the first impact speed is sqrt(2 g x0), above 6 m/s
    # for drop heights x0 > 36/(2 g) = 1.835 m. hypothesis must refute and shrink it.
    - name: impact speed below 6 m/s
      always: "v >= -6"
