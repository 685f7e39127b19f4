"""Install the ROS-free core library city_rescue (see src/city_rescue)."""
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["city_rescue", "city_rescue.sim"], package_dir={"": "src"}))
