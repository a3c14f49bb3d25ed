"""Simulated plants (drives' motors, mechanisms, links, potentiometers), no ROS: the plant
interface (`plant_interface`), the analytic joint (`plant`) and MuJoCo (`mujoco_plant`),
the shared motor model (`motors`) and pots (`pots`), and the factory a plant node builds
its plant with (`plants`)."""
