"""The offline rosdep database that catkin_lint checks package.xml against must name, for each
system dependency, a Debian package that scripts/setup installs: otherwise catkin_lint passes
while a fresh machine lacks the package."""
import os
import re
import xml.etree.ElementTree as ET

import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def setup_packages():
    text = open(os.path.join(REPO, "scripts", "setup")).read()
    block = re.search(r"^packages=\((.*?)^\)", text, flags=re.M | re.S).group(1)
    return set(block.split())


def system_dependencies():
    root = ET.parse(os.path.join(REPO, "package.xml")).getroot()
    names = {e.text.strip() for e in root if e.tag.endswith("depend")}
    return {n for n in names if n.startswith("python3-")}


def test_every_system_dependency_has_a_rosdep_key_installed_by_setup():
    keys = yaml.safe_load(open(os.path.join(REPO, "config", "rosdep.yaml")))
    installed = setup_packages()
    for dependency in system_dependencies():
        assert dependency in keys, "package.xml depends on %s, config/rosdep.yaml lacks it" % dependency
        for debian_package in keys[dependency]["debian"]:
            assert debian_package in installed, "%s: scripts/setup does not install %s" % (
                dependency, debian_package)
