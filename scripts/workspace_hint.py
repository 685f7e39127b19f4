"""The one message of every Python tool in scripts/ run outside the workspace's environment.

Run bare (`scripts/NAME`, `python3 scripts/NAME`), a tool cannot import city_rescue (its
generated messages live in .ws/devel): instead of a ModuleNotFoundError traceback it says in
one line how to run it. A wrapper imports this only when its own import failed; this file
sits beside the wrappers (on their sys.path) and installs beside them.
"""
import os
import sys


def exit_outside_workspace(script, error):
    """Exit 1 with the hint when `error` is city_rescue missing; any other missing module is a
    real fault of the environment the tool runs in: raised as it is."""
    if not (error.name or "").startswith("city_rescue"):
        raise error
    name = os.path.basename(script)
    sys.stderr.write("%s: %s: run it inside the workspace, as ./scripts/ros scripts/%s\n"
                     % (name, error, name))
    sys.exit(1)
