# The hand of the thesis' next step (§5.3): three fingers of three antagonistic joints,
# nine lever mechanisms, 18 motors. One description feeds the coupled model
# (vsa_ros.model.coupled), the MuJoCo model generated from it (vsa_ros.description.mjcf) and the
# nodes (parameter hand_file). Lengths in m, masses in kg, angles in rad.
#
# Joint convention as the single joint (DESIGN §3): q = 0 with the link straight along its
# finger, positive q toward the upper cable (flexion). Each finger's base: origin at its
# first joint axis, x along the straight finger, placed by xyz and a yaw about z, moving in
# a vertical plane (joint axes horizontal, positive q lifts the link, the links' weight
# loads the joints as the single joint's) or a horizontal one (joint axes vertical, positive
# q turns the finger clockwise seen from above, no gravity torque). This hand is the
# thesis' three fingers closing around a standing cylinder in a horizontal plane: two
# fingers on one side (index above middle), the thumb opposite.

# Which routing below the fingers use (vsa-bringup hand ... --routing NAME overrides).
routing: serial
# The namespace of its nodes, the plant `vsa-bringup hand sim` runs (mujoco; analytic
# simulates one joint only), its drive plan (an epos4_driver file under config/). Names
# follow the defaults (names: {joint: '{finger}_{joint}', motor: '{finger}_{joint}_{side}',
# lever: '{finger}_{joint}_lever_{side}'}): index_mcp, index_mcp_upper, index_mcp_lever_upper.
namespace: hand
plant: mujoco
drives: presets/hand_drives.yaml

mechanisms:
  # name -> a mechanism parameter file under config/ (its geometry, scale and lever limit;
  # the joint radius, limit and link of each hand joint are given below instead).
  lever_built: mechanism.yaml

fingers:
  index:
    base: {xyz: [-0.085, 0.055, 0.09], yaw: 0.0, plane: horizontal}
    joints: &finger_joints
      - {name: mcp, length_m: 0.045, mass_kg: 0.020, com_m: 0.0225, radius_m: 0.020,
         limit_rad: 1.309, mechanism: lever_built}
      - {name: pip, length_m: 0.030, mass_kg: 0.012, com_m: 0.015, radius_m: 0.015,
         limit_rad: 1.309, mechanism: lever_built}
      - {name: dip, length_m: 0.025, mass_kg: 0.008, com_m: 0.0125, radius_m: 0.012,
         limit_rad: 1.309, mechanism: lever_built}
  middle:
    base: {xyz: [-0.085, 0.055, 0.05], yaw: 0.0, plane: horizontal}
    joints: *finger_joints
  thumb:
    base: {xyz: [0.085, -0.055, 0.07], yaw: 3.141592653589793, plane: horizontal}
    joints: *finger_joints

# Cable routings. A routing lists, for each joint of a finger, its two cables (upper: pulls
# q positive; lower: negative) and, for each proximal joint a cable crosses on its way from
# the motor, the side it passes on and the radius of the idler pulley there (m). A cable
# acts on its own joint on its own side with that joint's radius_m. Every finger of the
# hand uses the chosen routing.
routings:
  # The thesis' picture: a distal joint's cables run over an idler on each proximal joint,
  # each on its own side. Turning a proximal joint lengthens one distal cable and shortens
  # the other, so the distal joint's springs also stiffen the proximal joints, and the
  # stiffness matrix has off-diagonal terms r_idler * r_j * (T'_upper + T'_lower).
  serial:
    pip:
      upper: [{joint: mcp, side: upper, radius_m: 0.010}]
      lower: [{joint: mcp, side: lower, radius_m: 0.010}]
    dip:
      upper: [{joint: mcp, side: upper, radius_m: 0.010},
              {joint: pip, side: upper, radius_m: 0.008}]
      lower: [{joint: mcp, side: lower, radius_m: 0.010},
              {joint: pip, side: lower, radius_m: 0.008}]
  # The rework that cancels the coupling: distal cables cross each proximal joint through
  # its axis (a hollow axle, radius 0), so a proximal joint's motion leaves their length
  # alone. R is then diagonal per joint: K = diag, and a distal cable's tension no longer
  # loads the proximal joints. Costs: a guide on each axle, friction where the cable bends.
  through_axis:
    pip:
      upper: [{joint: mcp, side: axis, radius_m: 0.0}]
      lower: [{joint: mcp, side: axis, radius_m: 0.0}]
    dip:
      upper: [{joint: mcp, side: axis, radius_m: 0.0}, {joint: pip, side: axis, radius_m: 0.0}]
      lower: [{joint: mcp, side: axis, radius_m: 0.0}, {joint: pip, side: axis, radius_m: 0.0}]

# MuJoCo model (vsa_ros.description.mjcf): joint damping and dry friction as the single joint's
# sim (config/sim.yaml dynamics), link inertia about the axis, the object to grasp.
sim:
  timestep_s: 0.001
  damping_nm_s_per_rad: 0.001
  frictionloss_nm: 0.0001
  armature_kg_m2: 0.0
  hard_limit_rad: 1.45              # mechanical stop of every joint
  link_width_m: 0.016
  # The object: a cylinder standing upright (axis z) on a stand (a box from the floor, z = 0,
  # up to the cylinder's bottom), xyz its centre.
  object: {radius_m: 0.03, length_m: 0.09, mass_kg: 0.4, xyz: [0.0, 0.0, 0.06],
           friction: 1.0}
