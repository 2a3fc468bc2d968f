# The shape of the paper's Fig. 3 (dos Santos et al., CCA 2006): a hybrid automaton with
# three kinematic states q0, q1, q3, every edge labelled by its target (β → q0, α → q1,
# π → q3). A generic stand-in for the robot spec specs/fig3_three_states.yaml: the
# performance indices gamma_qi are plain state variables with placeholder flows (the active
# state's index decays, the others recover), not the robot's kinematics.
#
# Switching rule (paper §IV): in q0 and q1 the invariant is gamma_i >= gamma_tol = 1; when it
# is violated the automaton goes to the state of maximum gamma. In q3 it stays until the sum
# of the other indices reaches gamma_saf = 2.2. Ties go to the edge declared first.
# With the values below a run goes q0 -> q1 -> q3 -> q0, the sequence of the paper's Fig. 5.
#   hybrid diagram specs/diagram_fig3_shape.yaml -o fig3.svg
#   hybrid simulate specs/diagram_fig3_shape.yaml --json -
name: fig3-three-states-shape
description: Shape of Fig. 3 (three kinematic states q0, q1, q3) with placeholder activities.
parameters: {rate: 0.1, gamma_tol: 1.0, gamma_saf: 2.2}
variables: [gamma_q0, gamma_q1, gamma_q3]
labels: [β, α, π]
locations:
  q0:
    description: initial kinematic state
    flow: {gamma_q0: -rate, gamma_q1: 0, gamma_q3: 0}
    invariant: gamma_q0 >= gamma_tol
  q1:
    description: kinematic state of type 1
    flow: {gamma_q0: rate/4, gamma_q1: -rate, gamma_q3: 0}
    invariant: gamma_q1 >= gamma_tol
  q3:
    description: kinematic state of type 3 (det Ns = 1)
    flow: {gamma_q0: 2*rate, gamma_q1: rate, gamma_q3: 0}
    invariant: gamma_q0 + gamma_q1 <= gamma_saf
edges:
  - {source: q0, target: q1, label: α, guard: "gamma_q0 <= gamma_tol and gamma_q1 >= gamma_q3"}
  - {source: q0, target: q3, label: π, guard: "gamma_q0 <= gamma_tol and gamma_q3 >= gamma_q1"}
  - {source: q1, target: q0, label: β, guard: "gamma_q1 <= gamma_tol and gamma_q0 >= gamma_q3"}
  - {source: q1, target: q3, label: π, guard: "gamma_q1 <= gamma_tol and gamma_q3 >= gamma_q0"}
  - {source: q3, target: q0, label: β, guard: "gamma_q0 + gamma_q1 >= gamma_saf and gamma_q0 >= gamma_q1"}
  - {source: q3, target: q1, label: α, guard: "gamma_q0 + gamma_q1 >= gamma_saf and gamma_q1 >= gamma_q0"}
initial: {location: q0, state: {gamma_q0: 1.5, gamma_q1: 1.3, gamma_q3: 1.2}}
simulation: {t_end: 9.5}
