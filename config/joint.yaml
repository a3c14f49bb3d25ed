# The single joint of the thesis (Chapter 2) as a description: one finger of one joint,
# two cables through the two lever mechanisms of mechanism.yaml. The same format as
# finger.yaml and hand.yaml (vsa_ros.description.description); its names give the single joint's
# contract (DESIGN §4): joint finger_joint, motors motor_upper/motor_lower, lever pots
# lever_upper/lever_lower, its topics (stiffness_setpoint, ...) in the namespace vsa.
#
#   vsa-bringup sim                  the joint on its own physics (plant: analytic)
#   vsa-bringup joint sim --plant mujoco    the same joint, the same nodes, in MuJoCo
#
# The link's mass, centre of mass, cable radius and limit are mechanism.yaml's (given again
# below); its inertia, damping and dry friction sim.yaml's (dynamics.*), so that both plants
# simulate one joint.

namespace: vsa
plant: analytic
drives: hardware.yaml
# Its nodes are the single joint's own (sim_plant, pot_sensor, commander), named by their
# last parameter file; mechanism.yaml first, as on the single joint: its joint and link
# values are the joint's. A finger's and the hand's are hand_sim, hand_pots, hand_commander.
nodes: {plant: [mechanism.yaml, sim.yaml], pots: [pot_sensor.yaml],
        commander: [mechanism.yaml, commander.yaml]}
names: {joint: '{finger}_{joint}', motor: 'motor_{side}', lever: 'lever_{side}', topics: ''}

mechanisms:
  lever_built: mechanism.yaml

fingers:
  finger:
    base: {xyz: [0.0, 0.0, 0.1], yaw: 0.0, plane: vertical}
    joints:
      - {name: joint, length_m: 0.05, mass_kg: 0.02, com_m: 0.025, radius_m: 0.02,
         limit_rad: 1.309, inertia_kg_m2: 2.0e-5, mechanism: lever_built}

# One joint: each cable acts on its own joint only.
routing: direct
routings:
  direct: {}

sim:
  timestep_s: 0.001
  damping_nm_s_per_rad: 0.001
  frictionloss_nm: 0.0001
  hard_limit_rad: 1.45
  link_width_m: 0.016
  object: null
