"""What the robot is, without ROS: a description file (config/joint.yaml, finger.yaml,
hand.yaml: fingers, joints, links, cable routings, mechanism files, names) read strictly,
and what is exported from it (URDF, MJCF, the topics of its nodes, variants of it)."""
