"""Authentication and authorisation on zenoh: mutual TLS with a throw-away CA, access control.

Everything on loopback. The CA and certificates are made fresh for the test session
(``cogarch.transport.certificates``), so nothing secret is kept in the repository.
"""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("zenoh")
pytest.importorskip("cryptography")

from cogarch.errors import ConfigError  # noqa: E402
from cogarch.components import Component  # noqa: E402
from cogarch.knowledge_graph.graph import KnowledgeGraph  # noqa: E402
from cogarch.runtime import Runtime  # noqa: E402
from cogarch.transport.certificates import make_test_ca  # noqa: E402
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica  # noqa: E402
from cogarch.transport.remote_activation import RemoteComponent, serve_activations  # noqa: E402
from cogarch.transport.settings import TlsFiles, load_transport_settings  # noqa: E402
from cogarch.transport.zenoh_session import (ZenohBus, ZenohSettings, open_bus,  # noqa: E402
                                             pick_free_port)

PEERS = ["owner", "reader", "watcher"]


@pytest.fixture(scope="module")
def certificates(tmp_path_factory: pytest.TempPathFactory) -> dict[str, TlsFiles]:
    directory = tmp_path_factory.mktemp("ca")
    ca, files = make_test_ca(directory, PEERS)
    rogue_ca, rogue = make_test_ca(directory / "rogue", ["owner"])  # right name, wrong CA
    tls = {name: TlsFiles(ca, f.certificate, f.private_key) for name, f in files.items()}
    tls["rogue"] = TlsFiles(rogue_ca, rogue["owner"].certificate, rogue["owner"].private_key)
    return tls


def settings(tls: TlsFiles, port: int, *, listen: bool) -> ZenohSettings:
    locator = f"tls/127.0.0.1:{port}"
    # The owner writes everything; the reader and the watcher only what every process sends
    # (heartbeats); the watcher may also publish its own "hello" key.
    return ZenohSettings(listen=[locator] if listen else None, connect=[] if listen else [locator],
                         tls=tls, peers={"owner": ["**"], "reader": ["cogarch/heartbeat/**"],
                                         "watcher": ["cogarch/heartbeat/**", "watch/hello"]})


class Received:
    """Every publication a bus receives, by key."""

    def __init__(self, bus: ZenohBus) -> None:
        self.keys: list[str] = []
        self.arrived = threading.Event()
        bus.subscribe("**", self._on)

    def _on(self, key: str, payload: bytes) -> None:
        self.keys.append(key)
        if key == "watch/hello":
            self.arrived.set()


def test_an_unauthenticated_peer_cannot_connect(certificates: dict[str, TlsFiles]) -> None:
    port = pick_free_port()
    graph = KnowledgeGraph()
    graph.add_node("robot", "robot")
    with ZenohBus("owner", settings(certificates["owner"], port, listen=True)) as owner:
        GraphPublisher(owner, graph, "robot")
        rogue_settings = settings(certificates["rogue"], port, listen=False)
        with ZenohBus("rogue", rogue_settings) as rogue, \
                ZenohBus("plain", connect=[f"tcp/127.0.0.1:{port}"]) as plain:
            replicas = [GraphReplica(bus, KnowledgeGraph(), "robot") for bus in (rogue, plain)]
            with ZenohBus("reader", settings(certificates["reader"], port, listen=False)) as ok:
                good = GraphReplica(ok, KnowledgeGraph(), "robot")
                assert good.wait_synced(timeout=10.0)  # the CA's own peers get in
                for replica in replicas:
                    assert not replica.wait_synced(timeout=0.5)
                assert not list(rogue.zenoh_session.info.peers_zid())
                assert not list(plain.zenoh_session.info.peers_zid())
                assert len(list(owner.zenoh_session.info.peers_zid())) == 1


def test_a_peer_without_write_rights_reads_but_cannot_write(
        certificates: dict[str, TlsFiles]) -> None:
    port = pick_free_port()
    graph = KnowledgeGraph()
    graph.add_node("robot", "robot", battery=0.9)
    with ZenohBus("owner", settings(certificates["owner"], port, listen=True)) as owner, \
            ZenohBus("reader", settings(certificates["reader"], port, listen=False)) as reader, \
            ZenohBus("watcher", settings(certificates["watcher"], port, listen=False)) as watcher:
        publisher = GraphPublisher(owner, graph, "robot")
        at_owner, at_reader = Received(owner), Received(reader)
        mirror, seen = KnowledgeGraph(), KnowledgeGraph()
        replica = GraphReplica(reader, mirror, "robot")
        watched = GraphReplica(watcher, seen, "robot")
        assert replica.wait_synced(timeout=10.0) and watched.wait_synced(timeout=10.0)
        assert seen.node("robot")["battery"] == 0.9  # the watcher can read
        forged = b'{"w":"' + publisher.feed.run.encode() + b'","s":2,"c":{"k":"node",' \
                 b'"id":"robot","a":{"type":"robot","battery":0.0}}}'
        targets = ["cogarch/feed/graph/robot/delta", "cogarch/feed/kb/robot/delta",
                   "cogarch/robot/owner/command"]
        deadline = time.monotonic() + 10.0
        while not (at_owner.arrived.is_set() and at_reader.arrived.is_set()):
            assert time.monotonic() < deadline, "the watcher's allowed key never arrived"
            for key in targets:
                watcher.publish(key, forged)
            watcher.publish("watch/hello", b"1")  # a key it may write: the link works
            time.sleep(0.05)
        for received in (at_owner, at_reader):
            assert not set(targets) & set(received.keys), received.keys
        graph.update_node("robot", battery=0.8)
        assert replica.wait_for(publisher.seq, timeout=5.0)
        assert mirror.node("robot")["battery"] == 0.8 and replica.feed.collisions == 0
        # An activation request makes the host act: it is a write, and the watcher has none.
        host = Runtime()
        host.add(Camera())
        serve_activations(host, owner)
        remote = Runtime()
        stand_in = remote.add(RemoteComponent("camera", host="owner", bus=watcher,
                                              request_timeout=1.0))
        remote.activate("camera")
        deadline = time.monotonic() + 10.0
        while stand_in.active and time.monotonic() < deadline:
            host.run(duration=0.05)
            remote.run(duration=0.05)
            time.sleep(0.01)
        assert stand_in.failed and "no activation host 'owner' answered" in \
            stand_in.failure_reason
        assert not host.is_active("camera")


class Camera(Component):
    name = "camera"


def test_listening_beyond_loopback_needs_tls_or_an_explicit_insecure(
        certificates: dict[str, TlsFiles], caplog: pytest.LogCaptureFixture) -> None:
    with pytest.raises(ConfigError, match="refusing to listen on .*0.0.0.0.* without auth"):
        ZenohSettings(listen=["tcp/0.0.0.0:7447"])
    with pytest.raises(ConfigError, match="tls/' locators only"):
        ZenohSettings(listen=["tcp/127.0.0.1:0"], tls=certificates["owner"])
    with pytest.raises(ConfigError, match="set tls too"):
        ZenohSettings(peers={"owner": ["**"]})
    ZenohSettings(listen=["tls/0.0.0.0:7447"], tls=certificates["owner"])  # authenticated
    with caplog.at_level(logging.WARNING):  # allowed when asked for, but never silently
        ZenohSettings(listen=["tcp/0.0.0.0:7447"], insecure=True)
    assert any("WITHOUT authentication" in r.message for r in caplog.records)


def test_transport_section_is_read_from_a_settings_file(
        certificates: dict[str, TlsFiles], tmp_path: Path) -> None:
    owner = certificates["owner"]
    port = pick_free_port()
    path = tmp_path / "robot.yaml"
    path.write_text(f"""
transport:
  robot: robot_a
  domain: 3
  listen: [tls/127.0.0.1:{port}]
  tls:
    ca: {owner.ca}
    certificate: {owner.certificate}
    private_key: {owner.private_key.name}
  peers:
    owner: ["3/robot_a/**"]
""")
    (tmp_path / owner.private_key.name).write_bytes(owner.private_key.read_bytes())
    loaded = load_transport_settings(path)
    assert loaded.robot == "robot_a" and loaded.domain == 3
    assert loaded.tls.private_key == tmp_path / owner.private_key.name  # relative to the file
    with open_bus("owner", loaded) as bus:
        assert bus.prefix == "3/robot_a"
    path.write_text("transport:\n  listen: [tcp/0.0.0.0:7447]\n  lease: 2\n")
    with pytest.raises(ConfigError, match=r"robot.yaml:2: transport.listen: refusing"):
        load_transport_settings(path)
    path.write_text("transport:\n  tls: {ca: a.pem}\n")
    with pytest.raises(ConfigError, match=r"transport.tls.certificate"):
        load_transport_settings(path)


def test_a_peer_given_the_activation_key_may_activate(certificates: dict[str, TlsFiles]) -> None:
    port = pick_free_port()
    locator = f"tls/127.0.0.1:{port}"
    peers = {"owner": ["**"], "watcher": ["cogarch/heartbeat/**",
                                          "cogarch/activation/owner/request"]}
    with ZenohBus("owner", ZenohSettings(listen=[locator], tls=certificates["owner"],
                                         peers=peers)) as owner, \
            ZenohBus("watcher", ZenohSettings(connect=[locator], tls=certificates["watcher"],
                                              peers=peers)) as watcher:
        host = Runtime()
        host.add(Camera())
        serve_activations(host, owner)
        remote = Runtime()
        stand_in = remote.add(RemoteComponent("camera", host="owner", bus=watcher,
                                              request_timeout=5.0))
        remote.activate("camera")
        deadline = time.monotonic() + 10.0
        while not host.is_active("camera") and not stand_in.failed \
                and time.monotonic() < deadline:
            host.run(duration=0.05)
            remote.run(duration=0.05)
            time.sleep(0.01)
        assert host.is_active("camera") and stand_in.active
