# commander: setpoints -> motor_commands (see msg_docs/ for topics and reactions).
/**/commander:
  ros__parameters:
    rate_hz: 100.0                     # control loop [Hz]
    max_motor_speed_rad_s: 2.0         # rate limit of each motor target [rad/s at the output]
    joint_state_timeout_s: 0.5         # stale joint_states -> hold [s]
    motor_state_timeout_s: 0.5         # stale motor_states -> hold [s]
    tracking_error_limit_rad: 0.3      # motor not following by more than this ... [rad]
    tracking_timeout_s: 1.0            # ... for longer than this -> fault [s]
    initial_stiffness_nm_per_rad: 0.3  # held until the first stiffness_setpoint [N*m/rad]
    initial_position_rad: 0.0          # held until the first position_setpoint [rad]
    diagnostics_period_s: 1.0
    motion:                            # joint_trajectory (msg_docs/joint_trajectory.md)
      max_motor_speed_rad_s: 3.0       # a trajectory needing more is rejected [rad/s output]
      feedforward: true                # add the link's dynamics torque along the path
      inertia_kg_m2: 2.0e-5            # link inertia (the sim's default link) [kg*m^2]
      viscous_nm_s_per_rad: 1.0e-3     # viscous friction [N*m*s/rad]
      coulomb_nm: 1.0e-4               # dry friction [N*m]
    action:                   # follow_joint_trajectory (msg_docs/follow_joint_trajectory.md)
      path_tolerance_rad: 0.0          # default of every joint position, 0: unchecked [rad]
      path_tolerance_stiffness_nm_per_rad: 0.0   # default of every joint stiffness [N*m/rad]
      goal_tolerance_rad: 0.0          # at the end, 0: unchecked [rad]
      goal_tolerance_stiffness_nm_per_rad: 0.0   # at the end, 0: unchecked [N*m/rad]
      goal_time_tolerance_s: 1.0       # the goal tolerance met within this after the end [s]
