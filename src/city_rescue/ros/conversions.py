"""Between ROS messages and the core's numbers: one place for each conversion."""
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import rospy
from geometry_msgs.msg import Quaternion, TransformStamped, Vector3

from city_rescue.common import validate
from city_rescue.common.angles import wrap_degrees
from city_rescue.common.pose import Pose2D
from city_rescue.common.pose_math import matrix_to_quaternion, quaternion_to_matrix, yaw_of, yaw_quaternion


def set_transform(transform, matrix):
    """Fill a geometry_msgs Transform from a 4 x 4 homogeneous matrix."""
    transform.translation = Vector3(*(float(v) for v in matrix[:3, 3]))
    transform.rotation = Quaternion(*(float(v) for v in matrix_to_quaternion(matrix[:3, :3])))
    return transform


def tower_transform(tower, map_from_camera, stamp):
    """TransformStamped map -> the tower's camera optical frame (a calibration on /tf_static)."""
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = "map"
    msg.child_frame_id = tower.optical_frame
    set_transform(msg.transform, map_from_camera)
    return msg


def fill_tag_detection(msg, detection, camera_from_tag=None):
    """Fill an AprilTagExtended or AprilTagDetection from a detection of the AprilTag pipeline
    or of the simulated towers (same field names); `camera_from_tag` is its 4 x 4 tag pose
    in the camera optical frame (AprilTag library tag frame). Without it, the detection's own
    `translation` and `quaternion()` (the simulated towers')."""
    if camera_from_tag is None:
        # In place: a new Vector3 and Quaternion per detection were half of the simulated
        # towers' message building (they send about 1500 a second with 10 bots).
        translation, rotation = msg.transform.translation, msg.transform.rotation
        translation.x, translation.y, translation.z = detection.translation.tolist()
        rotation.x, rotation.y, rotation.z, rotation.w = (float(v) for v in detection.quaternion())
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


def simple_loc_bots_data(bot, pose, stamp):
    """The /simple_loc_bots row of a pose, [bot, x, y, heading_deg, secs, nsecs] (2019's format):
    the one place a heading becomes degrees. stamp: the rospy.Time of pose.stamp."""
    return [float(bot), pose.x, pose.y, wrap_degrees(math.degrees(pose.heading_rad)),
            float(stamp.secs), float(stamp.nsecs)]


def simple_loc_bots_pose(data, now, limits, bounds):
    """(bot, Pose2D) of a /simple_loc_bots row, checked by common/validate (Rejected names
    what is wrong): the one place a heading in degrees becomes radians."""
    row = validate.simple_loc_pose(data, now, limits, bounds)
    return row.bot, Pose2D(row.x, row.y, math.radians(row.heading_deg), row.stamp)


def fill_status_pose(status, pose):
    """A BotStatus's pose and stamp (heading_deg: the message's unit) from a Pose2D."""
    status.pose_valid = True
    status.x, status.y = pose.x, pose.y
    status.heading_deg = math.degrees(pose.heading_rad)
    status.header.stamp = rospy.Time.from_sec(pose.stamp)


def status_pose(status):
    """The stamped Pose2D of a BotStatus (pose_valid), heading from the message's degrees."""
    return Pose2D(status.x, status.y, math.radians(status.heading_deg), status.header.stamp.to_sec())
