# A robot other than the paper's 2P4R, for the baseline tests: a 3R arm on a rail inclined at
# 30 degrees (prismatic s), with a 2-vector shoulder offset and an end-effector offset. The
# task (a short move towards the rail) keeps the arm away from q0's singularity (q2 = 0).
name: rail_3r
plugin: singularity_avoidance
robot:
  joints:
    - {name: s, type: prismatic, axis: [0.866, 0.5]}
    - {name: q1, type: revolute, offset: [0.2, 0.3]}
    - {name: q2, type: revolute, offset: 1.5}
    - {name: q3, type: revolute, offset: 1.0}
  end_effector: {offset: 0.3}
  initial: {s: 0.5, q1: 0.9, q2: -1.2, q3: 0.6}
states:
  q0: {secondary: [q1, q2, q3], vicinity: {q2: -0.5}}
  q1: {secondary: [s, q2, q3]}
task:
  duration: 2.0
  moves:
    - {coordinate: xe, displacement: -0.2, start: 0.0, end: 2.0}
    - {coordinate: ye, displacement: -0.1, start: 0.0, end: 2.0}
    - {coordinate: phie, displacement: 0.1, start: 0.0, end: 2.0}
avoidance:
  locations: [q0, q1]
  clik_gain: 2.0
simulation:
  t_end: 2.0
  method: DOP853
  rtol: 1.0e-10
  atol: 1.0e-12
