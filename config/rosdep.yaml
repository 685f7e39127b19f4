# rosdep keys of the system dependencies in package.xml, each with the Debian 12 package that
# scripts/setup installs. scripts/test points a private rosdep (ROSDEP_SOURCE_PATH in .ws/) at
# this file, so catkin_lint checks package.xml against it offline: the lab network reaches no
# rosdistro server. Catkin packages (std_msgs, rospy, ...) are found on ROS_PACKAGE_PATH.
python3-apriltag:
  debian: [python3-apriltag]
python3-matplotlib:
  debian: [python3-matplotlib]
python3-numpy:
  debian: [python3-numpy]
python3-opencv:
  debian: [python3-opencv]
python3-pytest:
  debian: [python3-pytest]
python3-yaml:
  debian: [python3-yaml]
