"""The simulated lane controller: the PI law of docs/interfaces.md section 6.

omega = k_d * d + k_theta * phi + k_Id * integral(d), v = v_bar, with the
LanePose convention (d > 0 left of the lane centre, phi > 0 rotated CCW from
the lane). The real 2020 pipeline sees the curve ahead in the camera image; the
simulated perception reports the lane curvature instead, and the law adds the
feed-forward v * curvature so curves are followed as tightly as straights.
"""
from dataclasses import dataclass


@dataclass
class LaneFollowerParams:
    v_bar: float = 0.19
    k_d: float = -6.0
    k_theta: float = -5.0
    k_Id: float = -0.3
    d_limit: float = 0.2615
    integral_limit: float = 0.3
    curvature_feedforward: bool = True


class LaneFollower:
    """PI lane controller with its integral state; one per bot."""

    def __init__(self, params=None):
        self.params = params or LaneFollowerParams()
        self.integral = 0.0

    def reset(self):
        self.integral = 0.0

    def command(self, d, phi, curvature, dt, speed_scale=1.0):
        """(v, omega) for a lane pose; speed_scale in [0, 1] slows down (0 stops) behind a bot."""
        p = self.params
        v = p.v_bar * max(0.0, min(1.0, speed_scale))
        if v == 0.0:
            return 0.0, 0.0
        d_err = max(-p.d_limit, min(p.d_limit, d))
        self.integral = max(-p.integral_limit, min(p.integral_limit, self.integral + d_err * dt))
        omega = p.k_d * d_err + p.k_theta * phi + p.k_Id * self.integral
        if p.curvature_feedforward:
            omega += v * curvature
        return v, omega
