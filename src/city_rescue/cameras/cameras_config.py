"""config/watchtower_cameras.yaml: one file for the three programs of the rendered-camera path
(watchtower_sim renders the images, apriltag_processor detects the tags, calibrate_towers
estimates the tower poses). Each loads the whole file with common/params.from_dict, so a typo
in any section stops whichever starts first, naming the file and the key."""
from dataclasses import dataclass
from typing import Any, Tuple

from city_rescue.cameras.apriltag_pipeline import ProcessorParams
from city_rescue.common.params import param

_POSITIVE = {"low": 0.0, "low_open": True}


@dataclass(frozen=True)
class CameraSimParams:
    """What watchtower_sim renders."""
    fps: float = param(10.0, **_POSITIVE)            # frames per second per tower
    static_fps: float = param(1.0, low=0.0)          # ... while it sees no bot (0: none)
    resolution: Tuple[int, int] = param((640, 480), low=1)
    encoding: str = param("jpeg", choices=("jpeg", "png"))
    jpeg_quality: int = param(90, low=0, high=100)
    noise_sigma: float = param(2.0, low=0.0)         # grey levels of Gaussian sensor noise
    seed: int = 0


@dataclass(frozen=True)
class TowerCalibrationParams:
    """calibrate_towers: how many ground-tag frames make a tower pose."""
    frames: int = param(10, low=1)                   # images per tower averaged
    timeout: float = param(30.0, **_POSITIVE)        # s: then the towers use what they have
    min_tags: int = param(2, low=1)                  # fewer ground tags seen: not calibrated


@dataclass(frozen=True)
class CamerasSettings:
    """The file's sections plus the keys the launch file sets per node."""
    map: str = ""                    # gd1 map (watchtower_sim, calibrate_towers)
    watchtowers_file: str = ""       # tower poses and cameras; empty (processor): ~towers are hostnames
    towers: Any = "all"              # "all", names or numbers (select_towers)
    output: str = ""                 # calibrate_towers: the calibrated tower file (required there)
    overwrite: bool = False          # calibrate_towers: may replace the shipped tower file
    sim: CameraSimParams = CameraSimParams()
    processor: ProcessorParams = ProcessorParams()
    calibration: TowerCalibrationParams = TowerCalibrationParams()
