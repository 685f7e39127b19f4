"""The layering the README's Development section describes: ROS client libraries are imported
only by ROS programs (src/city_rescue/ros/, nodes/ and tools/; tools are ROS programs too:
they start masters, nodes and bags). Everything else is plain Python, testable without ROS."""
import ast
import pathlib

PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "src" / "city_rescue"
ROS_LIBRARIES = {"rospy", "rosbag", "roslaunch", "tf2_ros", "rostest"}
ROS_PROGRAMS = {"ros", "nodes", "tools"}


def ros_imports(path):
    """(line, module) of every import of a ROS client library in a file, lazy ones too."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        found += [(node.lineno, name) for name in names if name.split(".")[0] in ROS_LIBRARIES]
    return found


def test_only_ros_nodes_and_tools_import_ros_client_libraries():
    offenders = ["%s:%d imports %s" % (path.relative_to(PACKAGE), line, name)
                 for path in sorted(PACKAGE.rglob("*.py"))
                 if path.relative_to(PACKAGE).parts[0] not in ROS_PROGRAMS
                 for line, name in ros_imports(path)]
    assert not offenders, "\n".join(offenders)


def test_the_rule_sees_lazy_imports(tmp_path):
    module = tmp_path / "lazy.py"
    module.write_text("def f():\n    import rospy\n    from rosbag import Bag\n")
    assert ros_imports(module) == [(2, "rospy"), (3, "rosbag")]
