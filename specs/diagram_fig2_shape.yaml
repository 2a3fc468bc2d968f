# The shape of the paper's Fig. 2 (dos Santos et al., CCA 2006): a hybrid automaton with
# four kinematic states q0..q3, complete but for self-loops (12 edges), every edge labelled
# by its target (β → q0, α → q1, θ → q2, π → q3). A generic stand-in for the robot spec
# specs/fig2_four_states.yaml: the performance indices gamma_qi are plain state variables with
# placeholder flows (the active state's index decays, the others recover), not the robot's
# kinematics.
#
# Switching rule (paper §IV): in q0, q1 and q2 the invariant is gamma_i >= gamma_tol = 1; when
# it is violated the automaton goes to the state of maximum gamma. In q3 it stays until the
# sum of the other indices reaches gamma_saf = 2.2. Ties go to the edge declared first.
# With the values below a run goes q0 -> q1 -> q2, the sequence of the paper's Fig. 8.
#   hybrid diagram specs/diagram_fig2_shape.yaml -o fig2.svg
#   hybrid simulate specs/diagram_fig2_shape.yaml --json -
name: fig2-four-states-shape
description: Shape of Fig. 2 (four kinematic states q0..q3) with placeholder activities.
parameters: {rate: 0.1, gamma_tol: 1.0, gamma_saf: 2.2}
variables: [gamma_q0, gamma_q1, gamma_q2, gamma_q3]
labels: [β, α, θ, π]
locations:
  q0:
    description: initial kinematic state
    flow: {gamma_q0: -rate, gamma_q1: 0, gamma_q2: 0, gamma_q3: 0}
    invariant: gamma_q0 >= gamma_tol
  q1:
    description: kinematic state of type 1
    flow: {gamma_q0: rate/4, gamma_q1: -rate, gamma_q2: 0, gamma_q3: 0}
    invariant: gamma_q1 >= gamma_tol
  q2:
    description: kinematic state of type 2
    flow: {gamma_q0: rate/4, gamma_q1: rate/8, gamma_q2: -rate, gamma_q3: 0}
    invariant: gamma_q2 >= gamma_tol
  q3:
    description: kinematic state of type 3 (det Ns = 1)
    flow: {gamma_q0: 2*rate, gamma_q1: rate, gamma_q2: rate/2, gamma_q3: 0}
    invariant: gamma_q0 + gamma_q1 + gamma_q2 <= gamma_saf
edges:
  - source: q0
    target: q1
    label: α
    guard: gamma_q0 <= gamma_tol and gamma_q1 >= gamma_q2 and gamma_q1 >= gamma_q3
  - source: q0
    target: q2
    label: θ
    guard: gamma_q0 <= gamma_tol and gamma_q2 >= gamma_q1 and gamma_q2 >= gamma_q3
  - source: q0
    target: q3
    label: π
    guard: gamma_q0 <= gamma_tol and gamma_q3 >= gamma_q1 and gamma_q3 >= gamma_q2
  - source: q1
    target: q0
    label: β
    guard: gamma_q1 <= gamma_tol and gamma_q0 >= gamma_q2 and gamma_q0 >= gamma_q3
  - source: q1
    target: q2
    label: θ
    guard: gamma_q1 <= gamma_tol and gamma_q2 >= gamma_q0 and gamma_q2 >= gamma_q3
  - source: q1
    target: q3
    label: π
    guard: gamma_q1 <= gamma_tol and gamma_q3 >= gamma_q0 and gamma_q3 >= gamma_q2
  - source: q2
    target: q0
    label: β
    guard: gamma_q2 <= gamma_tol and gamma_q0 >= gamma_q1 and gamma_q0 >= gamma_q3
  - source: q2
    target: q1
    label: α
    guard: gamma_q2 <= gamma_tol and gamma_q1 >= gamma_q0 and gamma_q1 >= gamma_q3
  - source: q2
    target: q3
    label: π
    guard: gamma_q2 <= gamma_tol and gamma_q3 >= gamma_q0 and gamma_q3 >= gamma_q1
  - source: q3
    target: q0
    label: β
    guard: gamma_q0 + gamma_q1 + gamma_q2 >= gamma_saf and gamma_q0 >= gamma_q1 and gamma_q0 >= gamma_q2
  - source: q3
    target: q1
    label: α
    guard: gamma_q0 + gamma_q1 + gamma_q2 >= gamma_saf and gamma_q1 >= gamma_q0 and gamma_q1 >= gamma_q2
  - source: q3
    target: q2
    label: θ
    guard: gamma_q0 + gamma_q1 + gamma_q2 >= gamma_saf and gamma_q2 >= gamma_q0 and gamma_q2 >= gamma_q1
initial: {location: q0, state: {gamma_q0: 1.5, gamma_q1: 1.3, gamma_q2: 1.2, gamma_q3: 1.1}}
simulation: {t_end: 9.5}
