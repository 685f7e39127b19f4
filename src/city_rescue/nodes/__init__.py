"""ROS nodes: each module is one node's body with a main(); the executables in nodes/ call it."""
