# A thermostat keeps the temperature x between 18 and 22 degrees.
#
#   on:  x' = 5 - 0.1 x  (heater on; equilibrium 50)   invariant x <= 22; off when x >= 22
#   off: x' = -0.1 x     (heater off; equilibrium 0)   invariant x >= 18; on  when x <= 18
#
# Closed form: from 20 the heater switches off after 10 ln(30/28) s; then every cycle takes
# 10 ln(22/18) s off and 10 ln(32/28) s on.
# The location names `on` and `off` are text: the loader reads YAML 1.2 booleans
# (only true/false), not YAML 1.1's on/off/yes/no.
#   hybrid simulate specs/thermostat.yaml --set x=19 --t-end 60 --csv run.csv
name: thermostat
description: Heater with hysteresis between 18 and 22 degrees (time in minutes).
parameters:
  heat: 5.0       # heating rate, degrees per minute
  k: 0.1          # cooling coefficient, 1 / minute
  low: 18.0       # switch the heater on at or below this temperature
  high: 22.0      # switch the heater off at or above this temperature
variables: [x]
labels: [turn_off, turn_on]
locations:
  on:
    flow: {x: heat - k*x}
    invariant: x <= high
  off:
    flow: {x: -k*x}
    invariant: x >= low
edges:
  - {source: on, target: off, label: turn_off, guard: x >= high}
  - {source: off, target: on, label: turn_on, guard: x <= low}
initial: {location: on, state: {x: 20.0}}
simulation: {t_end: 30, rtol: 1.0e-10, atol: 1.0e-12}
