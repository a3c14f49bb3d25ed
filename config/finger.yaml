# One finger of three antagonistic joints (the lab's step between the joint and the hand,
# thesis §5.3): the hand's finger standing in a vertical plane, so that the links' weight
# loads the joints as the single joint's does. Six cables through six lever mechanisms
# (mechanism.yaml), routed as the hand's serial routing: the distal cables over idlers on
# the proximal joints. The same format as joint.yaml and hand.yaml.
#
#   vsa-bringup finger sim | virtual_can | hardware

namespace: finger
plant: mujoco
drives: presets/finger_drives.yaml

mechanisms:
  lever_built: mechanism.yaml

fingers:
  finger:
    base: {xyz: [0.0, 0.0, 0.15], yaw: 0.0, plane: vertical}
    joints:
      - {name: mcp, length_m: 0.045, mass_kg: 0.020, com_m: 0.0225, radius_m: 0.020,
         limit_rad: 1.309, mechanism: lever_built}
      - {name: pip, length_m: 0.030, mass_kg: 0.012, com_m: 0.015, radius_m: 0.015,
         limit_rad: 1.309, mechanism: lever_built}
      - {name: dip, length_m: 0.025, mass_kg: 0.008, com_m: 0.0125, radius_m: 0.012,
         limit_rad: 1.309, mechanism: lever_built}

routing: serial
routings:
  serial:
    pip:
      upper: [{joint: mcp, side: upper, radius_m: 0.010}]
      lower: [{joint: mcp, side: lower, radius_m: 0.010}]
    dip:
      upper: [{joint: mcp, side: upper, radius_m: 0.010},
              {joint: pip, side: upper, radius_m: 0.008}]
      lower: [{joint: mcp, side: lower, radius_m: 0.010},
              {joint: pip, side: lower, radius_m: 0.008}]
  through_axis:
    pip:
      upper: [{joint: mcp, side: axis, radius_m: 0.0}]
      lower: [{joint: mcp, side: axis, radius_m: 0.0}]
    dip:
      upper: [{joint: mcp, side: axis, radius_m: 0.0}, {joint: pip, side: axis, radius_m: 0.0}]
      lower: [{joint: mcp, side: axis, radius_m: 0.0}, {joint: pip, side: axis, radius_m: 0.0}]

sim:
  timestep_s: 0.001
  damping_nm_s_per_rad: 0.001
  frictionloss_nm: 0.0001
  hard_limit_rad: 1.45
  link_width_m: 0.016
  object: null
