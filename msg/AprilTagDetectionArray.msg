# All tags detected in one image (duckietown_msgs/AprilTagDetectionArray, 2020+).
Header header
AprilTagDetection[] detections
