# Mechanism and joint parameters shared by the commander and sim_plant
# (ros2 run vsa_ros <node> --ros-args --params-file config/mechanism.yaml).
# Geometry is dimensionless (1 unit = motor-to-guide pulley centre distance); the
# `scale` and `joint` entries are SI (or N/mm where the name says so).
/**:
  ros__parameters:
    mechanism:
      kind: lever                   # lever, or slot (then path_file, or the path is generated)
      path_file: ''
      # Thesis Table 1, constrained optimum (the prototype as built), Appendix B script values.
      motor_radius: 0.23944
      spring_radius: 0.1498
      guide_radius: 0.232
      lever_length: 0.4958
      spring_length: 0.57977
      theta_i_deg: 64.663
      spring_constant: 3.7411
      pretension: 0.0
      cable_constant: 485.67
    scale:
      unit_length_mm: 50.0          # 1 model unit on the prototype
      spring_rate_n_per_mm: 1.892   # four 0.473 N/mm springs in parallel
    joint:
      radius_m: 0.02                # cable radius at the joint (not stated in the thesis)
      limit_rad: 1.309              # 75 deg: the cable meets its screw
      max_lever_angle_deg: 80.0     # above ~80 deg stiffness is too sensitive to control
    link:
      mass_kg: 0.02
      com_m: 0.025
      gravity_m_per_s2: 9.81
    friction:                       # the believed model's (vsa-calibrate fits them)
      coulomb_nm: 0.0               # dry friction at the joint: the static torque band
      tension_ratio: 0.0            # pivot / roller dry friction per N of cable tension
      viscous_nm_s_per_rad: 0.0     # at the joint (dynamic only)
