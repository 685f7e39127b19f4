"""A map without lanes (field1, calibration_map_int: asphalt only) is reported, not a crash: the
lane check runs before a tower layout is generated for the map (which has no road to watch)."""
import pytest

from city_rescue.tools import sim_lab_session
from public_maps import public_map_files

ROADLESS = "tiles:\n- [asphalt, asphalt, grass]\n- [asphalt, asphalt, asphalt]\ntile_size: 0.585\n"
FAULTS = [{"kind": "off_road", "at": 20.0}, {"kind": "stall", "at": 40.0}]


def roadless_maps(tmp_path):
    path = tmp_path / "asphalt_only.yaml"
    path.write_text(ROADLESS)
    public = [p for p in public_map_files() if p.stem in ("field1", "calibration_map_int")]
    return [path] + public


def no_lab(*_args, **_kwargs):
    raise AssertionError("a map without lanes must not start the lab")


def test_a_map_without_lanes_gives_every_fault_not_applicable_in_scenarios(tmp_path, monkeypatch):
    monkeypatch.setattr(sim_lab_session, "LabProcesses", no_lab)
    for path in roadless_maps(tmp_path):
        log = tmp_path / (path.stem + ".log")
        result = sim_lab_session.run_lab({"map": str(path), "bots": 3, "fit_bots": True, "duration": 60.0,
                                          "faults": FAULTS}, lambda *event: None, str(log))
        assert result["bots"] == 0 and result["map"] == path.stem
        assert [f["kind"] for f in result["faults"]] == ["off_road", "stall"]
        assert all(f["result"] == "not_applicable" and "no lane" in f["reason"] for f in result["faults"])
        assert not list(tmp_path.glob(path.stem + "*watchtowers*"))   # no layout was attempted


def test_a_map_without_lanes_in_the_demo_is_one_error_naming_the_map_and_its_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(sim_lab_session, "LabProcesses", no_lab)
    path = roadless_maps(tmp_path)[0]
    with pytest.raises(RuntimeError) as error:
        sim_lab_session.run_lab({"map": str(path), "bots": 3, "duration": 60.0, "faults": FAULTS},
                                lambda *event: None, str(tmp_path / "demo.log"))
    assert "3 bots do not fit on map %s: it holds at most 0" % path in str(error.value)
