"""Between ROS messages and the core's numbers: one place for each conversion."""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Quaternion, Vector3

from city_rescue.common.pose_math import matrix_to_quaternion, quaternion_to_matrix, yaw_of, yaw_quaternion


def set_transform(transform, matrix):
    """Fill a geometry_msgs Transform from a 4 x 4 homogeneous matrix."""
    transform.translation = Vector3(*(float(v) for v in matrix[:3, 3]))
    transform.rotation = Quaternion(*(float(v) for v in matrix_to_quaternion(matrix[:3, :3])))
    return transform


def fill_tag_detection(msg, detection, camera_from_tag=None):
    """Fill an AprilTagExtended or AprilTagDetection from a detection of the AprilTag pipeline
    or of the simulated towers (same field names); `camera_from_tag` is its 4 x 4 tag pose
    in the camera optical frame (AprilTag library tag frame). Without it, the detection's own
    `translation` and `quaternion()` (the simulated towers')."""
    if camera_from_tag is None:
        msg.transform.translation = Vector3(*(float(v) for v in detection.translation))
        msg.transform.rotation = Quaternion(*detection.quaternion())
    else:
        set_transform(msg.transform, camera_from_tag)
    msg.tag_id = detection.tag_id
    msg.tag_family = detection.family
    msg.hamming = detection.hamming
    msg.decision_margin = detection.decision_margin
    msg.homography = detection.homography.ravel().tolist()
    msg.center = detection.center.tolist()
    msg.corners = detection.corners.ravel().tolist()
    msg.pose_error = detection.pose_error
    return msg


def yaw_of_orientation(q):
    """Heading (radians, CCW from +x) of a geometry_msgs Quaternion's x axis on the floor.
    Raises ValueError for a non-finite or zero quaternion (malformed input)."""
    return yaw_of(quaternion_to_matrix((q.x, q.y, q.z, q.w)))


def yaw_orientation(yaw):
    """geometry_msgs Quaternion of a pure rotation about z by `yaw` radians."""
    return Quaternion(*(float(v) for v in yaw_quaternion(yaw)))


def diagnostic_array(statuses, stamp):
    """monitoring.input_health statuses as the DiagnosticArray of /diagnostics."""
    array = DiagnosticArray()
    array.header.stamp = stamp
    for status in statuses:
        array.status.append(DiagnosticStatus(
            level=status.level, name=status.name, message=status.message,
            hardware_id="", values=[KeyValue(key=k, value=v) for k, v in status.values]))
    return array
