"""The ``transport:`` settings: where to listen, which certificates, who may write what.

Safe by default: a session listens on loopback only. Listening on any other interface needs
mutual TLS (every peer shows a certificate signed by the robot's CA, and checks ours), or an
explicit ``insecure: true``, which is logged as a warning every time a session opens. With
``peers``, zenoh's access control lets each certificate (by its common name) write only the
keys listed for it; everything is readable by every listed peer, nothing by anyone else.

    transport:
      robot: robot_a            # namespace <domain>/<robot>/ before every key
      domain: 0
      listen: [tls/127.0.0.1:7447]
      connect: []
      lease: 2.0
      tls:                      # paths relative to this file
        ca: certs/ca.pem
        certificate: certs/robot_a.pem
        private_key: certs/robot_a-key.pem
      peers:                    # certificate common name -> key expressions it may write
        robot_a: ["0/robot_a/**"]
        watcher: []             # reads everything, writes nothing

See docs/transport.md for making the certificates and checking that it works.
"""

from __future__ import annotations

import ipaddress
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cogarch.errors import ConfigError

#: The liveliness tokens every peer may declare (its presence), in and out of namespaces.
PRESENCE_KEYS = ["cogarch/process/**", "*/*/cogarch/process/**"]
#: The queries every peer may send: snapshot queries of the change feeds. Other queries
#: (activation requests, lockstep ticks) make the receiver act, so they are writes.
SNAPSHOT_KEYS = ["cogarch/feed/**", "*/*/cogarch/feed/**"]

_READ = ["declare_subscriber", "declare_liveliness_subscriber", "liveliness_query"]
_WRITE = ["put", "delete", "reply", "query", "declare_queryable", "liveliness_token"]
_ENDPOINT_ADDRESS = re.compile(r"^[a-z-]+/(?P<host>\[[^\]]*\]|[^:/#?]*)")


@dataclass(frozen=True)
class TlsFiles:
    """This process's certificates for mutual TLS (PEM files).

    Attributes:
        ca: the certificate of the CA that signed every peer's certificate.
        certificate, private_key: this process's certificate (its common name is its name
            in access control) and key; used both to listen and to connect.
        verify_name: check that a listener's certificate names the address connected to
            (its subject alternative names); keep it on outside tests.
    """

    ca: Path
    certificate: Path
    private_key: Path
    verify_name: bool = True

    def check(self) -> None:
        """Raises ConfigError naming the first file that cannot be read."""
        for key in ("ca", "certificate", "private_key"):
            path = Path(getattr(self, key))
            if not path.is_file():
                raise ConfigError(f"no such file '{path}' (a PEM file; docs/transport.md shows "
                                  f"how to make a test CA)", key=f"transport.tls.{key}")

    def zenoh_config(self) -> dict[str, Any]:
        """The ``transport/link/tls`` section of a zenoh config."""
        key, cert = str(self.private_key), str(self.certificate)
        return {"root_ca_certificate": str(self.ca), "enable_mtls": True,
                "listen_private_key": key, "listen_certificate": cert,
                "connect_private_key": key, "connect_certificate": cert,
                "verify_name_on_connect": self.verify_name}


def endpoint_host(endpoint: str) -> str:
    """The address part of a locator: ``tcp/127.0.0.1:7447`` -> ``127.0.0.1``."""
    match = _ENDPOINT_ADDRESS.match(endpoint)
    return match.group("host").strip("[]") if match else ""


def is_loopback(endpoint: str) -> bool:
    """Whether a locator only reaches this machine (127.0.0.0/8, ::1, localhost, unix socket)."""
    if endpoint.startswith("unixsock-stream/"):
        return True
    host = endpoint_host(endpoint)
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name, or 0.0.0.0 / [::] (every interface)


def access_control_config(peers: Mapping[str, Sequence[str]]) -> dict[str, Any]:
    """zenoh's ``access_control`` section: listed peers read all, write only their keys.

    Rules apply to what this session receives (ingress) from each peer, matched by the
    common name of the certificate it presented; what this session sends to a listed peer
    (egress) is allowed, so each process enforces the rules for what it is sent.
    """
    names = sorted(peers)
    rules: list[dict[str, Any]] = [
        {"id": "cogarch-read", "permission": "allow", "flows": ["ingress", "egress"],
         "messages": _READ, "key_exprs": ["**"]},
        {"id": "cogarch-snapshots", "permission": "allow", "flows": ["ingress"],
         "messages": ["query"], "key_exprs": SNAPSHOT_KEYS},
        {"id": "cogarch-send", "permission": "allow", "flows": ["egress"],
         "messages": _WRITE, "key_exprs": ["**"]},
        {"id": "cogarch-presence", "permission": "allow", "flows": ["ingress"],
         "messages": ["liveliness_token"], "key_exprs": PRESENCE_KEYS},
    ]
    subjects: list[dict[str, Any]] = [{"id": "cogarch-peers", "cert_common_names": names}]
    policies: list[dict[str, Any]] = [
        {"rules": ["cogarch-read", "cogarch-snapshots", "cogarch-send", "cogarch-presence"],
         "subjects": ["cogarch-peers"]}]
    for name in names:
        writes = list(peers[name])
        if not writes:
            continue
        rules.append({"id": f"cogarch-write-{name}", "permission": "allow",
                      "flows": ["ingress"], "messages": _WRITE, "key_exprs": writes})
        subjects.append({"id": f"cogarch-peer-{name}", "cert_common_names": [name]})
        policies.append({"rules": [f"cogarch-write-{name}"], "subjects": [f"cogarch-peer-{name}"]})
    return {"enabled": True, "default_permission": "deny", "rules": rules,
            "subjects": subjects, "policies": policies}


def load_transport_settings(path: str | Path) -> Any:
    """The :class:`~cogarch.transport.zenoh_session.ZenohSettings` of a file's ``transport:``.

    Raises:
        ConfigError: naming the file, line and key of the first bad value.
    """
    from cogarch.sim.yaml_document import load_yaml

    root = load_yaml(path).section()
    node = root.get("transport")
    assert node is not None
    return transport_settings(node, Path(path).parent)


def transport_settings(node: Any, base: Path) -> Any:
    """Settings from a Located ``transport:`` mapping; relative paths are taken from ``base``."""
    from cogarch.transport.zenoh_session import ZenohSettings

    section = node.section()
    options: dict[str, Any] = {}
    for key in ("listen", "connect"):
        if section.has(key):
            options[key] = [item.text() for item in section.get(key).items()]
    if section.has("lease"):
        options["lease"] = section.value("lease", lambda n: n.number(0.1, 600))
    for key in ("multicast_scouting", "insecure"):
        if section.has(key):
            options[key] = section.value(key, lambda n: n.boolean())
    if section.has("robot"):
        options["robot"] = section.value("robot", lambda n: n.text())
    if section.has("domain"):
        options["domain"] = section.value("domain", lambda n: n.integer(0))
    if section.has("tls"):
        tls = section.get("tls").section()

        def path(key: str) -> Path:
            value = Path(tls.value(key, lambda n: n.text()))
            return value if value.is_absolute() else base / value

        options["tls"] = TlsFiles(path("ca"), path("certificate"), path("private_key"),
                                  tls.value("verify_name", lambda n: n.boolean(), True))
        tls.finish()
    if section.has("peers"):
        peers = section.get("peers").section()
        options["peers"] = {name: [item.text() for item in value.items()]
                            for name, value in peers}
    section.finish()
    try:
        return ZenohSettings(**options)
    except ConfigError as exc:  # add where the offending key is
        at = section.mapping.get((exc.key or "").split(".")[0], node)
        raise ConfigError(exc.message, file=node.file, line=at.line,
                          key=f"transport.{exc.key}" if exc.key else "transport") from None
