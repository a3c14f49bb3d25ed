# hand_commander: per-joint setpoints and hand trajectories -> the 18 motors, solved
# coupled (msg_docs/hand.md). Reactions as the single joint's commander, per joint and
# per finger.
/**/hand_commander:
  ros__parameters:
    hand_file: ''                      # '' = the installed config/hand.yaml
    routing: ''                        # '' = hand.yaml's; must match the plant's
    rate_hz: 100.0                     # control loop [Hz]
    max_motor_speed_rad_s: 2.0         # rate limit of each motor target [rad/s at the output]
    joint_state_timeout_s: 0.5         # a finger's joint_states stale -> that finger holds [s]
    motor_state_timeout_s: 0.5         # a finger's motor_states stale -> that finger holds [s]
    tracking_error_limit_rad: 0.3      # a motor not following by more than this ... [rad]
    tracking_timeout_s: 1.0            # ... for longer than this -> its finger faults [s]
    initial_stiffness_nm_per_rad: 0.3  # every joint, until its setpoint (clamped into reach)
    initial_position_rad: 0.0
    diagnostics_period_s: 1.0
    motion:
      max_motor_speed_rad_s: 3.0       # a hand trajectory needing more is rejected
      feedforward: true                # trajectories: add the torque the fingers' dynamics
                                       # need (links' inertia from hand.yaml) ...
      viscous_nm_s_per_rad: 0.001      # ... plus joint damping [N*m*s/rad]
      coulomb_nm: 0.0001               # ... and dry friction [N*m]
    action:                   # follow_joint_trajectory (msg_docs/follow_joint_trajectory.md)
      path_tolerance_rad: 0.0          # default of every joint position, 0: unchecked [rad]
      path_tolerance_stiffness_nm_per_rad: 0.0   # default of every joint stiffness [N*m/rad]
      goal_tolerance_rad: 0.0          # at the end, 0: unchecked [rad]
      goal_tolerance_stiffness_nm_per_rad: 0.0   # at the end, 0: unchecked [N*m/rad]
      goal_time_tolerance_s: 1.0       # the goal tolerance met within this after the end [s]
