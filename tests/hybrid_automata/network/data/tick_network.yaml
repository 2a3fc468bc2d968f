# Three components synchronised on the label `tick`, sharing the variables c, n, h:
# a clock (template `ticker`, period per instance), a counter and a leaking tank that
# receives n units at each tick. Closed form: ticks at k*P; between ticks h' = -k h.
name: tick-network
description: clock, counter and tank synchronised on tick
variables: [c, n, h, d]
components:
  ticker:
    variables: [c]
    labels: [tick]
    parameters: {P: null}
    locations:
      run: {flow: {c: 1}, invariant: c <= P}
    edges:
      - {source: run, target: run, label: tick, guard: c >= P, reset: {c: 0}}
  counter:
    variables: [n]
    labels: [tick]
    locations:
      count: {flow: {n: 0}}
    edges:
      - {source: count, target: count, label: tick, reset: {n: n + 1}}
  tank:
    variables: [h, n]
    labels: [tick]
    parameters: {k: 0.5}
    locations:
      low: {flow: {h: -k*h}}
      high: {flow: {h: -k*h}}
    edges:
      - {source: low, target: high, label: tick, reset: {h: h + n}}
      - {source: high, target: low, label: tick, reset: {h: h + n}}
  slow:
    variables: [c]
    labels: [tock]
    parameters: {P: null}
    locations:
      run: {flow: {c: 1}, invariant: c <= P}
    edges:
      - {source: run, target: run, label: tock, guard: c >= P, reset: {c: 0}}
network:
  clock: {component: ticker, bind: {c: c, tick: tick}, constants: {P: 1.0}}
  count: {component: counter, bind: {n: n, tick: tick}}
  tank: {component: tank, bind: {h: h, n: n, tick: tick}, constants: {k: 0.25}}
  other: {component: slow, bind: {c: d}, constants: {P: 1.5}}
initial:
  location: {tank: low}
  state: {c: 0, n: 0, h: 1, d: 0}
simulation: {t_end: 3.5, rtol: 1.0e-10, atol: 1.0e-12}
