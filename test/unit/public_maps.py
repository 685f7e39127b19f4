"""The 45 public Duckietown maps the map tests run over: ../shared/duckietown-world-maps beside
the checkout when it is there (CI), else the copy scripts/setup takes from the
duckietown-world-daffy package (.ws/public_maps, 44 maps) with the lab map of maps/."""
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "duckietown-world-maps"
FETCHED = REPO / ".ws" / "public_maps"
COUNT = 45


def public_map_files():
    """Sorted paths of the 45 public maps, or [] when neither copy is there."""
    shared = sorted(SHARED.glob("*.yaml"))
    if len(shared) == COUNT:
        return shared
    fetched = sorted(FETCHED.glob("*.yaml")) + [REPO / "maps" / "ethz_amod_lab_k31.yaml"]
    return sorted(fetched, key=lambda path: path.name) if len(fetched) == COUNT else []


WHERE = "%s or %s (scripts/setup fetches it)" % (SHARED, FETCHED)
