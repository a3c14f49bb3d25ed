"""Day one on a joint, without ROS: the motion checks, the wiring diagnosis and the motor
zero offsets from the potentiometers."""
