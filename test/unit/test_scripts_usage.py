"""The scripts' own usage: `./scripts/test --help` prints its usage and runs nothing (it
used to start the ten-minute suite); the demo and the scenarios refuse what they cannot do
(no bots, bots without nodes, rviz without a display, an --only that matches nothing,
--repeat 0) with exit 2 and a message, before starting anything or overwriting a report; a
Python tool run outside the workspace's environment says in one line how to run it."""
import os
import pathlib
import subprocess
import sys
import time

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_test_help_prints_usage_without_running_the_suite():
    started = time.monotonic()
    result = subprocess.run([str(REPO / "scripts" / "test"), "--help"], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert "./scripts/test -k map" in result.stdout
    assert "check-fresh-install" in result.stdout
    assert "===" not in result.stdout            # no suite started
    assert time.monotonic() - started < 10


def test_test_refuses_an_unknown_option():
    result = subprocess.run([str(REPO / "scripts" / "test"), "--bogus"], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2
    assert "unknown option --bogus" in result.stderr


def session(*args, env=None, cwd=None):
    return subprocess.run([str(REPO / "scripts" / "sim_lab_session"), *args], capture_output=True, text=True,
                          timeout=60, env=env, cwd=cwd)


@pytest.mark.parametrize("bots, options, says", [("0", [], "at least one bot"),
                                                 ("13", ["--bot-nodes"], "bots 1 to 12 only"),
                                                 ("2,13", ["--bot-nodes"], "not 13"),
                                                 ("101", [],
                                                  "names 100 vehicles; bot 101 and on would carry no tag"),
                                                 ("11", ["--map", "maps/two_loops_3way.yaml"],
                                                  "11 bots do not fit on map maps/two_loops_3way.yaml: it "
                                                  "holds at most 10")])
def test_demo_refuses_bots_it_cannot_simulate(bots, options, says):
    result = session("demo", "--bots", bots, *options, cwd=str(REPO))
    assert result.returncode == 2 and says in result.stderr, result.stderr
    assert "ROS master" not in result.stdout          # refused before anything started


def test_demo_rviz_without_a_display_is_refused_on_its_own_output():
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    result = session("demo", "--rviz", env=env)
    assert result.returncode == 2
    assert "--rviz needs a display" in result.stderr and "rviz_screenshot" in result.stderr


def test_scenarios_only_with_no_match_is_refused_and_keeps_the_report(tmp_path):
    report = tmp_path / "scenarios.json"
    report.write_text("{}")
    result = session("scenarios", "--only", "no_such_run", "--out", str(report))
    assert result.returncode == 2
    assert "--only no_such_run matches no run" in result.stderr and "curves" in result.stderr
    assert report.read_text() == "{}"


def test_scenarios_repeat_zero_is_refused():
    result = session("scenarios", "--repeat", "0")
    assert result.returncode == 2 and "--repeat 0" in result.stderr


@pytest.mark.parametrize("tool", [["sim_lab_session", "demo"], ["sim_lab_session", "scenarios"], ["replay"],
                                  ["record"], ["rescue_status"], ["inject_fault"], ["rviz_screenshot"]],
                         ids=" ".join)
def test_every_option_of_a_tool_is_explained_in_its_help(tool):
    result = subprocess.run([str(REPO / "scripts" / tool[0]), *tool[1:], "--help"], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    for k, line in enumerate(lines):
        if not line.startswith("  -") or line.strip().startswith("-h, --help"):
            continue
        words = line.split("  ")
        explained_here = len([w for w in words if w.strip()]) >= 2
        explained_below = k + 1 < len(lines) and lines[k + 1].startswith(" " * 6) \
            and not lines[k + 1].strip().startswith("-")
        assert explained_here or explained_below, "%s: option without help: %s" % (" ".join(tool), line)


PYTHON_TOOLS = sorted(path.name for path in (REPO / "scripts").iterdir()
                      if path.is_file() and path.read_text().startswith("#!/usr/bin/python3"))


def test_the_python_tools_are_found():
    assert {"bench_rescue", "rescue_status", "sim_lab_session", "city_map"} <= set(PYTHON_TOOLS)
    assert len(PYTHON_TOOLS) >= 19


@pytest.mark.parametrize("tool", PYTHON_TOOLS)
def test_a_tool_run_outside_the_workspace_says_how_to_run_it(tool, tmp_path):
    bare = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}      # no sourced workspace, no PYTHONPATH
    result = subprocess.run([str(REPO / "scripts" / tool), "--help"], capture_output=True, text=True,
                            timeout=60, env=bare, cwd=str(tmp_path))
    assert result.returncode == 1
    assert result.stderr == "%s: No module named 'city_rescue': run it inside the workspace, as " \
        "./scripts/ros scripts/%s\n" % (tool, tool)
    assert result.stdout == ""


def test_the_hint_passes_on_any_other_missing_module():
    sys.path.insert(0, str(REPO / "scripts"))
    try:
        from workspace_hint import exit_outside_workspace
    finally:
        sys.path.remove(str(REPO / "scripts"))
    missing = ModuleNotFoundError("No module named 'numpy'", name="numpy")
    with pytest.raises(ModuleNotFoundError) as raised:
        exit_outside_workspace("scripts/bench_rescue", missing)
    assert raised.value is missing
