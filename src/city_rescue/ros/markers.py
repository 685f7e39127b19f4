"""visualization_msgs/Marker from the core's MarkerSpec (monitoring/viz_markers): every node
that draws in rviz builds specs there and converts them here, one way."""
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from city_rescue.monitoring import viz_markers as viz
from city_rescue.ros.conversions import yaw_orientation

MARKER_TYPES = {
    viz.ARROW: Marker.ARROW, viz.CUBE: Marker.CUBE, viz.SPHERE: Marker.SPHERE,
    viz.CYLINDER: Marker.CYLINDER, viz.TEXT: Marker.TEXT_VIEW_FACING,
    viz.LINE_STRIP: Marker.LINE_STRIP, viz.LINE_LIST: Marker.LINE_LIST,
    viz.CUBE_LIST: Marker.CUBE_LIST, viz.TRIANGLE_LIST: Marker.TRIANGLE_LIST,
}


def marker_message(spec, frame_id, stamp=None):
    """The Marker of one MarkerSpec in `frame_id` (stamp: rospy.Time, default zero)."""
    marker = Marker(header=Header(frame_id=frame_id))
    if stamp is not None:
        marker.header.stamp = stamp
    if spec.kind == viz.DELETE_ALL:
        marker.action = Marker.DELETEALL
        return marker
    marker.ns, marker.id = spec.ns, spec.id
    if spec.kind == viz.DELETE:
        marker.action = Marker.DELETE
        return marker
    marker.type = MARKER_TYPES[spec.kind]
    marker.action = Marker.ADD
    marker.pose.position = Point(*spec.position)
    marker.pose.orientation = yaw_orientation(spec.yaw)
    marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
    marker.color = ColorRGBA(*spec.color)
    marker.points = [Point(*p) for p in spec.points]
    marker.colors = [ColorRGBA(*c) for c in spec.colors]
    marker.text = spec.text
    return marker


def marker_array(specs, frame_id, stamp=None):
    return MarkerArray(markers=[marker_message(spec, frame_id, stamp) for spec in specs])
