"""Transports: in-process by default, zenoh for several processes or machines.

zenoh itself is imported only when a :class:`ZenohBus` opens (the ``dist`` extra).
"""

from cogarch.transport.bus import Bus, InProcessBus, InProcessNetwork, TransportError
from cogarch.transport.graph_replication import GraphPublisher, GraphReplica, GraphReplication
from cogarch.transport.namespace import Namespaced
from cogarch.transport.remote_activation import (ActivationHost, RemoteComponent, place_remotely,
                                                 serve_activations)
from cogarch.transport.settings import TlsFiles, load_transport_settings
from cogarch.transport.zenoh_session import (ZenohBus, ZenohSettings, loopback, open_bus,
                                             pick_free_port)

__all__ = [
    "ActivationHost", "Bus", "GraphPublisher", "GraphReplica", "GraphReplication",
    "InProcessBus", "InProcessNetwork", "Namespaced", "RemoteComponent", "TlsFiles",
    "TransportError", "ZenohBus", "ZenohSettings", "load_transport_settings", "loopback",
    "open_bus", "pick_free_port", "place_remotely", "serve_activations",
]
