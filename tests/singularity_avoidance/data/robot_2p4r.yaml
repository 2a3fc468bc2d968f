# The paper's 2P4R mobile manipulator (dos Santos et al., IEEE CCA 2006, §V):
# a base with prismatic x, y and revolute phi, carrying a planar 3R arm q1, q2, q3.
# Units: metres and radians. See docs/robot-plugin.md for the format.
name: robot_2p4r
description: >-
  Robot section of the paper's 2P4R (a1 = 2.5 m, a2 = 2 m, x0 = y0 = 1 m) with the
  singular-vicinity postures of the four kinematic states q0..q3 of Fig. 2.
plugin: singularity_avoidance

robot:
  joints:
    - {name: x, type: prismatic, axis: [1, 0]}
    - {name: y, type: prismatic, axis: [0, 1]}
    - {name: phi, type: revolute}
    - {name: q1, type: revolute}                # on the base rotation axis, at (x, y)
    - {name: q2, type: revolute, offset: 2.5}   # a1: link q1 -> q2
    - {name: q3, type: revolute, offset: 2.0}   # a2: link q2 -> q3
  end_effector: {offset: 0.0}                   # reference point on the q3 axis
  initial: {x: 1.0, y: 1.0, phi: 0.0, q1: 0.3, q2: 1.2, q3: -0.5}
  initial_secondary: [q1, q2, q3]

# Kinematic states: secondary joints and the singular vicinity q_sv of gamma (eq. 7).
# Joints not listed in a vicinity take their robot.initial value.
states:
  q0: {secondary: [q1, q2, q3], vicinity: {q2: 0.78}}                  # theta2_sv = 0.78 rad
  q1: {secondary: [y, q1, q3], vicinity: {phi: 0.0, q1: 0.5, q2: 0.0}} # (phi+q1) = (phi+q1+q2) = 0.5
  q2: {secondary: [x, q1, q2], vicinity: {phi: 0.0, q1: 1.15}}         # (phi+q1)_sv = 1.15 rad
  q3: {secondary: [x, y, phi]}                                         # det = 1: no vicinity
