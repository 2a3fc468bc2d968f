name: four_states
description: test
plugin: singularity_avoidance
robot:
  joints:
    - {name: x, type: prismatic, axis: [1, 0]}
    - {name: y, type: prismatic, axis: [0, 1]}
    - {name: phi, type: revolute}
    - {name: q1, type: revolute}
    - {name: q2, type: revolute, offset: 2.5}
    - {name: q3, type: revolute, offset: 2.0}
  end_effector: {offset: 0.0}
  initial: {x: 1.0, y: 1.0, phi: 0.0, q1: 0.3, q2: 1.2, q3: -0.5}
states:
  q0: {secondary: [q1, q2, q3], vicinity: {q2: 0.78}, label: β}
  q1: {secondary: [y, q1, q3], vicinity: {phi: 0.0, q1: 0.5, q2: 0.0}, label: α}
  q2: {secondary: [x, q1, q2], vicinity: {phi: 0.0, q1: 1.15}, label: θ}
  q3: {secondary: [x, y, phi], label: π}
task:
  duration: 25
  moves:
    - {coordinate: xe, displacement: 2.0, start: 0, end: 10}
    - {coordinate: ye, displacement: 1.5, start: 12.5, end: 22.5}
    - {coordinate: phie, target: 0.52, start: 0, end: 25}
avoidance:
  locations: [q0, q1, q2, q3]
  maneuver: {duration: 10, alpha: source, alpha_joints: [q1, q2, q3]}
simulation: {t_end: 25, rtol: 1.0e-10, atol: 1.0e-12}
