"""The docker/ images and compose file are checked here because no Docker engine is
at hand: Dockerfiles through the official BuildKit parser (PyPI `dockerfile`),
compose through docker-compose's own schema (`docker-compose config`), entrypoints
with `bash -n` and by running them against a stand-in `roslaunch`."""
import os
import pathlib
import stat
import subprocess

import dockerfile
import pytest
import yaml

REPO = pathlib.Path(__file__).resolve().parents[2]
DOCKER = REPO / "docker"
DOCKERFILES = ["Dockerfile.server", "Dockerfile.duckiebot"]
ENTRYPOINTS = ["entrypoint_server.sh", "entrypoint_duckiebot.sh"]
# Instructions the Docker builder accepts (the parser itself takes any word).
KNOWN_INSTRUCTIONS = {
    "ADD", "ARG", "CMD", "COPY", "ENTRYPOINT", "ENV", "EXPOSE", "FROM", "HEALTHCHECK",
    "LABEL", "MAINTAINER", "ONBUILD", "RUN", "SHELL", "STOPSIGNAL", "USER", "VOLUME",
    "WORKDIR",
}
IN_IMAGE = pathlib.PurePosixPath("/opt/city_rescue")


def parse(name):
    return dockerfile.parse_file(str(DOCKER / name))


@pytest.mark.parametrize("name", DOCKERFILES)
def test_dockerfile_uses_only_real_instructions_and_starts_from_debian_12(name):
    commands = parse(name)
    assert {c.cmd for c in commands} <= KNOWN_INSTRUCTIONS
    assert commands[0].cmd == "FROM"
    assert commands[0].value == ("debian:bookworm",)


@pytest.mark.parametrize("name", DOCKERFILES)
def test_dockerfile_installs_the_package_with_scripts_setup(name):
    commands = parse(name)
    copies = [c.value for c in commands if c.cmd == "COPY"]
    assert (".", str(IN_IMAGE)) in copies
    assert any("./scripts/setup" in c.value[0] for c in commands if c.cmd == "RUN")


@pytest.mark.parametrize("name,entrypoint", zip(DOCKERFILES, ENTRYPOINTS))
def test_dockerfile_entrypoint_is_an_executable_script_of_the_repository(name, entrypoint):
    (command,) = [c for c in parse(name) if c.cmd == "ENTRYPOINT"]
    assert command.json, "exec form, so signals reach roslaunch"
    assert command.value == (str(IN_IMAGE / "docker" / entrypoint),)
    assert os.stat(DOCKER / entrypoint).st_mode & stat.S_IXUSR


@pytest.mark.parametrize("name", ENTRYPOINTS + ["ros_env.sh"])
def test_entrypoint_is_valid_bash(name):
    result = subprocess.run(["bash", "-n", str(DOCKER / name)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_compose_file_passes_the_compose_schema():
    result = subprocess.run(
        ["docker-compose", "-f", str(DOCKER / "compose.yaml"), "config", "-q"],
        capture_output=True, text=True, env=dict(os.environ, MAP_NAME="ethz_amod_lab_k31"))
    assert result.returncode == 0, result.stderr


def test_compose_file_tells_how_to_watch_the_lab_from_the_host():
    text = (DOCKER / "compose.yaml").read_text()
    assert "docker-compose -f docker/compose.yaml up" in text and "docker compose" not in text
    assert "export ROS_MASTER_URI=http://localhost:11311" in text
    assert "rviz.launch" in text


def test_compose_runs_server_and_simulated_lab_on_the_server_master():
    services = yaml.safe_load((DOCKER / "compose.yaml").read_text())["services"]
    assert set(services) == {"server", "lab"}
    for service in services.values():
        assert (DOCKER / service["build"]["context"]).resolve() == REPO
        assert (REPO / service["build"]["dockerfile"]).is_file()
        # Host networking: the host's own ROS tools and rviz reach the lab's master and nodes.
        assert service["network_mode"] == "host"
        assert service["environment"]["ROS_MASTER_URI"] == "http://localhost:${ROS_MASTER_PORT:-11311}"
        assert service["environment"]["ROS_HOSTNAME"] == "localhost"
    assert services["lab"]["command"][0] == "sim-lab"
    assert services["server"]["command"] == ["server", "monitored:=all"]
    assert services["server"]["environment"]["USE_SIM_TIME"] == "true"   # the lab's /clock


@pytest.fixture
def fake_roslaunch(tmp_path):
    """A `roslaunch` first on PATH: run(entrypoint, *args, **env) gives the process
    result and the sorted `ROS_MASTER_URI args` lines of the launches it made."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    log = tmp_path / "calls"
    script = bin_dir / "roslaunch"
    # Launches an entrypoint runs side by side stay up until FAKE_LAUNCHES of them have
    # started (5 s at most), as real ones would: the first to end stops the others.
    script.write_text(
        "#!/bin/sh\n"
        f'echo "$ROS_MASTER_URI $*" >> "{log}"\n'
        "i=0\n"
        f'while [ "$(wc -l < "{log}")" -lt "${{FAKE_LAUNCHES:-1}}" ] && [ $i -lt 100 ]; do\n'
        "  sleep 0.05; i=$((i + 1))\n"
        "done\n")
    script.chmod(0o755)

    def run(entrypoint, *args, **env):
        log.unlink(missing_ok=True)
        base = {k: v for k, v in os.environ.items()
                if k not in ("ROS_MASTER_URI", "LAB_ROS_MASTER_IP", "MAP_NAME", "VEHICLE_NAME")}
        base["PATH"] = f"{bin_dir}:{base['PATH']}"
        result = subprocess.run([str(DOCKER / entrypoint), *args], capture_output=True,
                                text=True, env={**base, **env}, timeout=30)
        calls = sorted(log.read_text().splitlines()) if log.exists() else []
        return result, calls

    return run


needs_workspace = pytest.mark.skipif(
    not (REPO / ".ws" / "devel" / "setup.bash").exists(), reason="workspace not built")


@needs_workspace
def test_server_entrypoint_launches_the_server_on_the_map_named_by_map_name(fake_roslaunch):
    result, calls = fake_roslaunch("entrypoint_server.sh", MAP_NAME="ethz_amod_lab_k31")
    assert result.returncode == 0, result.stderr
    assert calls == [f"http://localhost:11311 {REPO}/launch/rescue_server.launch "
                     f"map:={REPO}/maps/ethz_amod_lab_k31.yaml"]


@needs_workspace
def test_server_on_a_simulated_lab_runs_on_sim_time_with_the_given_arguments(fake_roslaunch):
    result, calls = fake_roslaunch("entrypoint_server.sh", "server", "monitored:=all",
                                   USE_SIM_TIME="true")
    assert result.returncode == 0, result.stderr
    assert calls == [f"http://localhost:11311 {REPO}/launch/rescue_server.launch "
                     f"{REPO}/docker/sim_time.launch map:={REPO}/maps/ethz_amod_lab_k31.yaml "
                     "monitored:=all"]


@needs_workspace
def test_lab_master_ip_gives_the_master_uri_unless_it_is_set(fake_roslaunch):
    _, calls = fake_roslaunch("entrypoint_server.sh", LAB_ROS_MASTER_IP="192.168.1.187")
    assert calls[0].startswith("http://192.168.1.187:11311 ")
    _, calls = fake_roslaunch("entrypoint_server.sh", "server",
                              LAB_ROS_MASTER_IP="192.168.1.187",
                              ROS_MASTER_URI="http://10.0.0.2:11311")
    assert calls[-1].startswith("http://10.0.0.2:11311 ")


@needs_workspace
def test_unknown_map_name_stops_the_container_naming_the_file(fake_roslaunch):
    result, calls = fake_roslaunch("entrypoint_server.sh", MAP_NAME="no_such_lab")
    assert result.returncode != 0
    assert "maps/no_such_lab.yaml" in result.stderr
    assert calls == []


@needs_workspace
def test_bot_entrypoint_bridges_its_own_master_to_the_lab(fake_roslaunch):
    result, calls = fake_roslaunch("entrypoint_duckiebot.sh", VEHICLE_NAME="autobot26",
                                   ROS_MASTER_URI="http://localhost:11311",
                                   LAB_ROS_MASTER_IP="192.168.1.187", FAKE_LAUNCHES="2")
    assert result.returncode == 0, result.stderr
    assert calls == [
        "http://localhost:11311 --wait city_rescue bridge.launch veh:=autobot26 "
        "lab_master_uri:=http://192.168.1.187:11311",
        "http://localhost:11311 city_rescue duckiebot.launch veh:=autobot26",
    ]


@needs_workspace
def test_bot_entrypoint_without_a_vehicle_name_refuses_to_start(fake_roslaunch):
    result, calls = fake_roslaunch("entrypoint_duckiebot.sh")
    assert result.returncode != 0
    assert "VEHICLE_NAME" in result.stderr
    assert calls == []


@needs_workspace
def test_sim_lab_joins_the_server_master(fake_roslaunch):
    result, calls = fake_roslaunch("entrypoint_duckiebot.sh", "sim-lab", "bots:=3",
                                   ROS_MASTER_URI="http://server:11311")
    assert result.returncode == 0, result.stderr
    assert calls == [f"http://server:11311 --wait {REPO}/docker/simulated_lab.launch "
                     f"map:={REPO}/maps/ethz_amod_lab_k31.yaml "
                     f"watchtowers:={REPO}/config/watchtowers/ethz_amod_lab_k31.yaml bots:=3"]


@needs_workspace
@pytest.mark.parametrize("launch,args,nodes", [
    ("simulated_lab.launch", ["map:=%s" % (REPO / "maps" / "ethz_amod_lab_k31.yaml"),
                              "watchtowers:=%s" % (REPO / "config" / "watchtowers" /
                                                   "ethz_amod_lab_k31.yaml")],
     {"/city_sim", "/sim_watchtowers"}),
    ("sim_time.launch", [], set()),
])
def test_docker_launch_files_load(launch, args, nodes):
    """roslaunch resolves them (includes, args, config files) without starting anything."""
    result = subprocess.run(["roslaunch", "--nodes", str(DOCKER / launch)] + args,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert nodes <= set(result.stdout.split())


def test_docker_build_context_leaves_out_the_local_workspace():
    for name in DOCKERFILES:
        ignored = (DOCKER / f"{name}.dockerignore").read_text().split()
        assert ".ws" in ignored and ".git" in ignored
