"""Two towers placed like the AMoD lab's (0.6 m, pitched 62-65 deg), each seeing 3-4 ground
tags of the lab map: the shared scene of the camera rendering and calibration tests."""
import os

from city_rescue.common.watchtowers import Watchtower

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LAB_MAP = os.path.join(REPO, "maps", "ethz_amod_lab_k31.yaml")
TOWER_A = Watchtower("watchtower104", (1.17, 2.33, 0.59), 65.0, 62.0)
TOWER_B = Watchtower("watchtower108", (1.5, 1.45, 0.6), 90.0, 65.0)
