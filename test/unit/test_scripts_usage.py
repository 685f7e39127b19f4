"""The scripts' own usage: `./scripts/test --help` prints its usage and runs nothing (it
used to start the ten-minute suite); a wrong option is refused with exit 2."""
import pathlib
import subprocess
import time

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
