"""The commands that open a transport read the mission config's ``transport:`` section.

``cogarch run CHALLENGE --split`` is the command that opens one: its two processes use the
certificates, access control and namespace of the challenge's config.yaml; a bad value there
is one error naming the file, line and key, before anything runs.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest

from cogarch.cli import EXIT_INVALID_INPUT, main
from cogarch.elevator.world import load_config
from cogarch.transport.bus import TransportError

CHALLENGE = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"


class _Robot:
    base_frame = "base_link"
    radius = 0.3

    def people_observations(self) -> list[Any]:
        return []


def challenge_with(tmp_path: Path, transport: str) -> Path:
    """A copy of the elevator challenge whose config.yaml ends with ``transport``."""
    directory = tmp_path / "challenge"
    shutil.copytree(CHALLENGE, directory)
    config = directory / "config.yaml"
    config.write_text(config.read_text() + "\n" + transport)
    return directory


def line_of(path: Path, text: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


@pytest.mark.parametrize("section, key, expected", [
    ("transport:\n  listen: [tcp/0.0.0.0:7447]\n", "listen", "refusing to listen"),
    ("transport:\n  lease: fast\n", "lease", "number"),
    ("transport:\n  insecure: maybe\n", "insecure", ""),
    ("transport:\n  tls: {ca: ca.pem}\n", "tls", "certificate"),
    ("transport:\n  lisen: [tcp/127.0.0.1:7447]\n", "lisen", "listen"),
])
def test_a_bad_transport_value_in_the_config_is_one_error_naming_file_line_and_key(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], section: str, key: str,
        expected: str) -> None:
    directory = challenge_with(tmp_path, section)
    config = directory / "config.yaml"
    assert main(["run", str(directory), "--split", "--quiet"]) == EXIT_INVALID_INPUT
    error = capsys.readouterr().err
    assert f"config.yaml:{line_of(config, key + ':')}" in error, error
    assert f"transport.{key}" in error and expected in error, error
    assert "Traceback" not in error and len(error.strip().splitlines()) == 1


def test_a_config_without_a_transport_section_has_none() -> None:
    assert load_config(CHALLENGE).transport is None


@pytest.fixture()
def mtls_challenge(tmp_path: Path) -> Any:
    """A challenge whose transport is mutual TLS with access control (a throw-away CA)."""
    from cogarch.transport.certificates import make_test_ca

    def make(writes: str) -> Path:
        directory = challenge_with(tmp_path, f"""transport:
  robot: robot_a                    # both processes in the namespace 3/robot_a/
  domain: 3
  listen: [tls/127.0.0.1:0]
  tls:                              # relative to config.yaml
    ca: certs/ca.pem
    certificate: certs/robot.pem
    private_key: certs/robot-key.pem
  peers:
    robot: {writes}
""")
        make_test_ca(directory / "certs", ["robot"])
        return directory

    return make


def test_a_split_run_opens_the_configs_mutual_tls_and_access_control(mtls_challenge) -> None:
    pytest.importorskip("zenoh")
    from cogarch.runtime import Runtime
    from cogarch.transport.lockstep import SplitPeopleDetector

    directory = mtls_challenge('["**"]')
    config = load_config(directory)
    assert config.transport.tls.ca == directory / "certs" / "ca.pem"
    runtime = Runtime(robot=_Robot())
    with SplitPeopleDetector(runtime, settings=config.transport,
                             settings_file=directory / "config.yaml") as split:
        opened = split.bus.inner.settings  # the bus is the namespace's view of the session
        assert split.bus.prefix == "3/robot_a"
        assert opened.authenticated and opened.peers == {"robot": ["**"]}
        assert split.locator.startswith("tls/127.0.0.1:") and not split.locator.endswith(":0")
        assert opened.listen == [split.locator]  # TLS only: no plain-TCP way in
        runtime.activate("people_detector")
        runtime.run(duration=0.35)
        assert split.stand_in.requests == 5 and not split.stand_in.failed  # activate + 4 ticks


def test_the_configs_access_control_binds_the_split_run(mtls_challenge) -> None:
    pytest.importorskip("zenoh")
    from cogarch.runtime import Runtime
    from cogarch.transport.lockstep import SplitPeopleDetector

    directory = mtls_challenge("[]")  # the tracker's certificate may write nothing: no replies
    config = load_config(directory)
    with pytest.raises(TransportError, match="did not serve"):
        SplitPeopleDetector(Runtime(robot=_Robot()), settings=config.transport,
                            settings_file=directory / "config.yaml", start_timeout=4.0)


def test_settings_without_the_file_they_came_from_are_refused(mtls_challenge) -> None:
    from cogarch.runtime import Runtime
    from cogarch.transport.lockstep import SplitPeopleDetector

    config = load_config(mtls_challenge('["**"]'))
    with pytest.raises(ValueError, match="settings_file"):
        SplitPeopleDetector(Runtime(robot=_Robot()), settings=config.transport)
