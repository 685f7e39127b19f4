"""The wire contract: our messages must carry the md5sums of the real duckietown_msgs
(docs/interfaces.md), or a real autolab refuses every connection."""
import pytest

import city_rescue.msg as msgs
import city_rescue.srv as srvs

DUCKIETOWN_MD5 = {
    "BoolStamped": "542e22b190dc8e6eb476d50dda88feb7",
    "Twist2DStamped": "3fc0942a3082e78d7ded4a58ea1e2d0c",
    "FSMState": "3c94938238cecfe40fdf747aae8abbaa",
    "WheelsCmdStamped": "edbf8d24194d839b1982a6a991b552c6",
    "Pose2DStamped": "013fad68aad141d90a055e21fb791e63",
    "LanePose": "4124b9e06f7f0e9603fe7046ce2b93b0",
    "AprilTagExtended": "1ca0d2f82762ea5d7ea60150ab894e3f",
    "AprilTagDetection": "a831190390fbef881c141df7b86598db",
    "AprilTagDetectionArray": "21f977fd1654c0bf67532acd641c3d4d",
}

FSM_STATES = [
    "LANE_FOLLOWING", "INTERSECTION_COORDINATION", "INTERSECTION_CONTROL",
    "NORMAL_JOYSTICK_CONTROL", "SAFE_JOYSTICK_CONTROL", "PARKING", "ARRIVE_AT_STOP_LINE",
    "LANE_RECOVERY", "INTERSECTION_RECOVERY", "CALIBRATING", "CALIBRATING_CALC",
]


@pytest.mark.parametrize("name,md5", sorted(DUCKIETOWN_MD5.items()))
def test_message_md5_matches_duckietown(name, md5):
    assert getattr(msgs, name)._md5sum == md5


def test_set_fsm_state_service_has_state_request_and_empty_response():
    assert srvs.SetFSMStateRequest.__slots__ == ["state"]
    assert srvs.SetFSMStateResponse.__slots__ == []


def test_fsm_state_constants_are_declared_quoted_as_upstream():
    # genmsg keeps the quotes of `string X="X"` in the value, exactly as
    # duckietown_msgs does; nodes therefore compare against plain state names.
    for state in FSM_STATES:
        assert getattr(msgs.FSMState, state) == '"%s"' % state


def test_bot_status_names_every_distress_class():
    classes = ["NORMAL_OPERATION", "OUT_OF_LANE", "WRONG_HEADING", "STUCK_AT_INTERSECTION",
               "STUCK_IN_INTERSECTION", "STUCK_GENERAL", "DEBUG"]
    assert [getattr(msgs.BotStatus, c) for c in classes] == list(range(7))
