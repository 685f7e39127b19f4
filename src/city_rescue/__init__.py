"""City Rescue core: ROS-free algorithms (maps, classifier, controllers, FSM, simulator)."""
