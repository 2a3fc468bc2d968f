# Two water tanks (Alur & Henzinger): tank i leaks at rate v_i; an inflow w feeds one tank at a
# time and is switched to the other tank as soon as that one is empty.
#
#   fill1: x1' = w - v1, x2' = -v2   invariant x2 >= 0; to fill2 when x2 <= 0
#   fill2: x1' = -v1, x2' = w - v2   invariant x1 >= 0; to fill1 when x1 <= 0
#
# With w = 0.75 < v1 + v2 = 1 the total volume falls at 0.25 per second, from 2 to 0 at t = 8:
# the switches at t = 2, 5, 6.5, 7.25, 7.625, ... accumulate at the Zeno time 8 and the run
# ends with the termination cause `zeno`.
name: water-tanks
description: Two leaking tanks, one inflow switched between them; Zeno at t = 8.
parameters: {w: 0.75, v1: 0.5, v2: 0.5}
variables: [x1, x2]
labels: [switch_to_2, switch_to_1]
locations:
  fill1:
    flow: {x1: w - v1, x2: -v2}
    invariant: x2 >= 0
  fill2:
    flow: {x1: -v1, x2: w - v2}
    invariant: x1 >= 0
edges:
  - {source: fill1, target: fill2, label: switch_to_2, guard: x2 <= 0}
  - {source: fill2, target: fill1, label: switch_to_1, guard: x1 <= 0}
initial: {location: fill1, state: {x1: 1.0, x2: 1.0}}
simulation: {t_end: 10, rtol: 1.0e-10, atol: 1.0e-12}
