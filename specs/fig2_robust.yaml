# The case study of specs/fig2_four_states.yaml (Fig. 2) with the ROBUST switching
# options on (docs/robust-switching.md): every maneuver quintic starts from the joint's current
# position and velocity with ZERO acceleration and lasts 14 s, and a state is entered only when
# its gamma is at least gamma_tol (the type-3 state being the fallback). The paper's rule lets the joint
# rates grow geometrically in a cascade of switches at some initial postures and task
# amplitudes; this one does not, over the widened ranges of `verify:` below.
# Nominal task: q0 -> q1 -> q2 -> q0 (the paper's sequence; other switch times than the paper's rule).
#
# Units: metres, radians, seconds. Every other choice is that of specs/fig2_four_states.yaml
# (docs/reconstruction.md).
name: four_states_robust
description: >-
  2P4R mobile manipulator (base x, y, phi; arm q1, q2, q3; a1 = 2.5 m, a2 = 2 m) tracking
  2 m along x, a steady state, then 1.5 m along y while phi_e aligns to 0.52 rad, with the
  singularity-avoidance automaton of Fig. 2 (kinematic states q0, q1, q2, q3).
plugin: singularity_avoidance

robot:
  joints:
    - {name: x, type: prismatic, axis: [1, 0]}   # base, along the world x axis
    - {name: y, type: prismatic, axis: [0, 1]}   # base, along the world y axis
    - {name: phi, type: revolute}                # base rotation
    - {name: q1, type: revolute}                 # arm joint 1, on the base rotation axis
    - {name: q2, type: revolute, offset: 2.5}    # a1 = 2.5 m from q1
    - {name: q3, type: revolute, offset: 2.0}    # a2 = 2.0 m from q2
  end_effector: {offset: 0.0}                    # reference point on the q3 axis
  # Open point: the initial arm posture. x0 = y0 = 1 m (paper). The arm starts "elbow
  # negative" with gamma_0 = 1.40, gamma_1 = 1.39: q0 is valid and q1 is the best fallback.
  initial: {x: 1.0, y: 1.0, phi: 0.0, q1: 1.64, q2: -1.39, q3: 0.79}
  initial_secondary: [q1, q2, q3]

# Kinematic states (§V): secondary joints, the singular-vicinity posture of gamma (eq. 7; the
# joints not listed keep their initial value) and the label of the edges entering the state.
states:
  q0: {secondary: [q1, q2, q3], vicinity: {q2: 0.78}, label: β}                   # det = a1 a2 sin(q2)
  q1: {secondary: [y, q1, q3], vicinity: {phi: 0.0, q1: 0.5, q2: 0.0}, label: α}  # (phi+q1) = (phi+q1+q2) = 0.5
  q2: {secondary: [x, q1, q2], vicinity: {phi: 0.0, q1: 1.15}, label: θ}          # det = a1 cos(phi+q1)
  q3: {secondary: [x, y, phi], label: π}                                          # det = 1

# Open point: the task's timing and profile. Minimum-jerk (quintic) rest-to-rest moves.
task:
  duration: 25.0
  moves:
    - {coordinate: xe, displacement: 2.0, start: 0.0, end: 10.0}     # 2 m along x
    - {coordinate: ye, displacement: 1.5, start: 12.5, end: 22.5}    # after a steady state, 1.5 m along y
    - {coordinate: phie, target: 0.52, start: 0.0, end: 25.0}        # phi_e aligns to 0.52 rad

avoidance:
  locations: [q0, q1, q2, q3]      # Fig. 2
  initial: q0
  gamma_tol: 1.0                   # invariant gamma_i >= 1 in q0, q1, q2
  gamma_saf: 2.2                   # leave q3 when the others' gammas sum to 2.2
  clik_gain: 1.0                   # K of Psi*_e = Psi_e + K (xi_d - xi), 1/s
  tie_break: [q0, q1, q2, q3]         # equal gammas: the first listed wins
  maneuver:
    duration: 14.0                 # T of the eq. 9 quintic (12 s in the paper reading; 14 s keeps
                                   # the paper's nominal sequence with start_acceleration: zero)
    start_acceleration: zero       # robust: a0 = 0 (velocity continuous; the acceleration may jump)
    alpha: source                  # open point: alpha = 1/gamma of the state left, at the switch (= 1)
    alpha_joints: [q1, q2, q3]     # the base joints keep their current position (paper, §V.A)
  switching:
    entry_margin: 0.0              # robust: enter a state only when its gamma >= gamma_tol + 0
                                   # (the type-3 state q3 is the fallback); null = the paper's rule
  recovery:                        # open point: what the arm does in q3
    mode: home                     # arm joints return to their initial posture ...
    duration: 6.0                  # ... by quintics of 6 s, from their current p, v, a

simulation:
  t_end: 25.0
  method: DOP853
  rtol: 1.0e-11
  atol: 1.0e-12
  max_step: 0.25                   # evidence: docs/reconstruction.md, "Step bound" (tracking 1e-11 m)
  euler_dt: 0.002                  # the paper's fixed-step Euler (hybrid simulate --method Euler)

# `hybrid verify specs/fig2_robust.yaml --examples 500 --jobs 2 --seed 0` and the corner grid
# `python benchmarks/corner_campaign.py specs/fig2_robust.yaml` (docs/robust-switching.md): the
# claims over ranges wider than those of specs/fig2_four_states.yaml.
verify:
  examples: 500
  seed: 0
  vary:
    plugin:
      robot.initial.q1: [1.3, 2.0]               # rad; nominal 1.64
      robot.initial.q2: [-1.8, -1.1]             # rad; nominal -1.39 (elbow negative)
      task.moves.0.displacement: [0.5, 3.0]      # m along x; nominal 2.0
      task.moves.1.displacement: [0.5, 2.5]      # m along y; nominal 1.5
  properties:
    - name: joint rates stay below 3
      always: "max(abs(qdot_x), abs(qdot_y), abs(qdot_phi), abs(qdot_q1), abs(qdot_q2), abs(qdot_q3)) <= 3"
    - name: reaches t_end
      termination: [t_end]
    - name: tracking error bound
      always: "position_error <= 1e-6 and orientation_error <= 1e-6"
    - name: joint velocities continuous
      continuous: [qdot_x, qdot_y, qdot_phi, qdot_q1, qdot_q2, qdot_q3]
      tolerance: 1.0e-6                          # m/s, rad/s
    # In the type-3 state q3, gamma_active is its constant det = 1 (= gamma_tol): there the
    # bound holds trivially and q3 is covered by the invariants (sum of the others' gammas).
    - name: minimum active gamma
      always: "gamma_active >= gamma_tol - 1e-6"
    - name: location invariants
      invariants: true
