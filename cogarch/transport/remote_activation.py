"""Component activation across processes: requests, liveliness tokens and leases.

A process that runs components serves activation requests with an :class:`ActivationHost`
(itself a component of its runtime). Another process stands in for such a component with a
:class:`RemoteComponent`: activating the stand-in asks the host to activate the real one, on
behalf of the activator ``remote:<process-id>/<component>``, and the runtime's usual BICA
reference counting does the rest on both sides. The host releases a remote process's
activations when

- its liveliness token disappears (the process died or the network lost it: zenoh notices a
  killed process within milliseconds, a frozen one when the transport lease expires), or
- no heartbeat came from it within the host's ``lease`` seconds: a process whose runtime
  stopped ticking is hung even if its transport threads still answer.

Every process is known by its process id *and* the random run id of its bus: two processes
given the same id (two hosts whose ``<host>-<pid>`` coincide, two copies started as ``main``)
hold separate activations, are released separately, and are reported as a conflict.

When the host disappears (it died, restarted, or the network split), the stand-in does not
fail at once: its link is *lost*, its activators hear ``on_dependency_lost(name, reason)``
(when they define it), and it asks again as soon as a host of that name is back; once the
activation is re-established they hear ``on_dependency_restored(name)``. It fails (so that
its activators hear ``on_dependency_failed``) when the host refuses, does not answer in time,
stays away longer than ``recovery_timeout``, reports that the real component failed, or
released the activation. Keys, for host ``H`` and component ``C``::

    cogarch/activation/H/request     queryable  {"op": "activate"|"deactivate", "component": C,
                                                 "process": P, "run": R, "activator": A}
    cogarch/activation/H/events/C    publications  {"kind": ..., "detail": ..., "activator": ...}
    cogarch/heartbeat/P/R            publications from run R of the activating process P
    cogarch/process/P/R              liveliness token of every bus
"""

from __future__ import annotations

import json
import logging
import threading
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cogarch.components import Component, ComponentState
from cogarch.errors import CogarchError
from cogarch.transport.bus import (Bus, Handle, Request, check_name, parse_process_token,
                                   process_token_expr)

ACTIVATION_PREFIX = "cogarch/activation"
HEARTBEAT_PREFIX = "cogarch/heartbeat"
REMOTE_PREFIX = "remote:"

log = logging.getLogger(__name__)


_MAX_PENDING = 1000  # activation requests queued before the host refuses more

#: One run of a process: (process id, run id).
Run = tuple[str, str]


def remote_activator(process_id: str, run_id: str, component: str) -> str:
    """The activator name the host records for ``component`` of run ``run_id`` of a process."""
    return f"{REMOTE_PREFIX}{process_id}@{run_id}/{component}"


def request_key(host: str) -> str:
    return f"{ACTIVATION_PREFIX}/{check_name(host, 'host process id')}/request"


def events_key(host: str, component: str) -> str:
    return f"{ACTIVATION_PREFIX}/{host}/events/{check_name(component, 'component name')}"


@dataclass(frozen=True)
class Release:
    """The host withdrew a remote activation because its process died or hung."""

    time: float
    component: str
    activator: str
    reason: str


class ActivationHost(Component):
    """Activates this runtime's components for other processes, and releases them on loss.

    Requests are queued by the transport and handled in :meth:`step`, in the runtime's thread.

    Args:
        bus: the bus to the other processes; requests are served as this bus's process id.
        lease: seconds without a heartbeat after which a remote process counts as hung.
        name: component name (default ``activation_host``).
        rate_hz: how often requests and leases are handled.

    Attributes:
        releases: every activation released because its process died or hung.
    """

    name = "activation_host"
    rate_hz = 50.0

    def __init__(self, bus: Bus, *, lease: float = 2.0, name: str | None = None,
                 rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        if lease <= 0:
            raise ValueError(f"activation_host: lease must be > 0 s, got {lease}")
        self.bus = bus
        self.lease = float(lease)
        self.releases: list[Release] = []
        self._lock = threading.Lock()
        self._requests: deque[Request] = deque()
        self._lost: deque[Run] = deque()
        self._heard: dict[Run, float] = {}      # run -> monotonic time of its last sign
        self._held: dict[Run, set[tuple[str, str]]] = {}  # run -> (component, activator)
        self._grants: dict[tuple[str, str], int] = {}  # (component, activator) -> grant number
        self._next_grant = 0
        self._alive: dict[str, set[str]] = {}   # process id -> its live run ids
        self.conflicts: list[str] = []
        self._handles: list[Handle] = []
        self._unsubscribe: Any = None

    @property
    def host(self) -> str:
        return self.bus.process_id

    def held(self) -> dict[Run, list[tuple[str, str]]]:
        """The remote activations held now: (process, run) -> [(component, activator)]."""
        return {p: sorted(h) for p, h in self._held.items() if h}

    # ------------------------------------------------------------------------ lifecycle
    def on_activate(self) -> None:
        bus = self.bus
        self._handles = [
            bus.serve(request_key(self.host), self._queue_request),
            bus.subscribe(f"{HEARTBEAT_PREFIX}/*/*", self._on_heartbeat),
            bus.watch_tokens(process_token_expr(), self._on_alive, self._on_lost),
        ]
        self._unsubscribe = self.runtime.subscribe(self._on_runtime_event)

    def step(self) -> None:
        with self._lock:
            requests, self._requests = list(self._requests), deque()
            lost, self._lost = list(self._lost), deque()
        # Losses first: a process cut off and back sends its new request after the loss.
        for run in lost:
            self._release(run, "its process left the network (died or disconnected)")
        for request in requests:
            self._handle(request)
        now = time.monotonic()
        for process, held in list(self._held.items()):
            if held and now - self._heard.get(process, now) > self.lease:
                self._release(process, f"no heartbeat for {self.lease:g} s (process hung)")

    def on_deactivate(self) -> None:
        for handle in self._handles:
            handle.close()
        self._handles = []
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None
        with self._lock:
            pending, self._requests = list(self._requests), deque()
        for request in pending:
            request.reply_error(f"activation host '{self.host}' stopped")
            request.finish()
        for process in list(self._held):
            self._release(process, f"activation host '{self.host}' stopped")

    # -------------------------------------------------------------- transport threads
    def _queue_request(self, request: Request) -> None:
        with self._lock:
            full = len(self._requests) >= _MAX_PENDING
            if not full:
                self._requests.append(request)
        if full:  # a flood of requests must not grow without bound
            request.reply_error(f"activation host '{self.host}' is busy: "
                                f"{_MAX_PENDING} requests waiting")
            request.finish()

    def _on_heartbeat(self, key: str, payload: bytes) -> None:
        run = parse_process_token(key)
        with self._lock:
            if run in self._held:  # only runs holding activations: bounded by them
                self._heard[run] = time.monotonic()

    def _on_alive(self, key: str) -> None:
        process, run = parse_process_token(key)
        with self._lock:
            runs = self._alive.setdefault(process, set())
            runs.add(run)
            several = sorted(runs) if len(runs) > 1 else None
        if several:
            message = (f"{len(several)} processes on the network are called '{process}' "
                       f"(runs {', '.join(several)}); each is tracked on its own, but give "
                       f"them distinct process ids")
            log.warning("activation host '%s': %s", self.host, message)
            self.conflicts.append(message)

    def _on_lost(self, key: str) -> None:
        process, run = parse_process_token(key)
        with self._lock:
            self._alive.get(process, set()).discard(run)
            self._lost.append((process, run))

    # --------------------------------------------------------------- runtime's thread
    def _handle(self, request: Request) -> None:
        try:
            message = json.loads(request.payload)
            op, component = message["op"], message["component"]
            process, proxy, run_id = message["process"], message["activator"], message["run"]
            check_name(process, "process id")
            check_name(run_id, "run id")
            if op not in ("activate", "deactivate") or not isinstance(component, str) \
                    or not isinstance(proxy, str) or not proxy:
                raise ValueError(f"bad request {message}")
        except (ValueError, KeyError, TypeError, CogarchError) as exc:
            request.reply_error(f"malformed activation request: {exc}")
            request.finish()
            return
        activator = remote_activator(process, run_id, proxy)
        run = (process, run_id)
        with self._lock:
            self._heard[run] = time.monotonic()
        held = self._held.setdefault(run, set())
        try:
            if op == "activate":
                instance = self.runtime.activate(component, activator)
                held.add((component, activator))
                if (component, activator) not in self._grants:
                    self._next_grant += 1
                    self._grants[(component, activator)] = self._next_grant
                reply: dict[str, Any] = {"ok": True, "state": instance.state.value,
                                         "reason": instance.failure_reason, "lease": self.lease,
                                         "run": self.bus.run_id,
                                         "grant": self._grants[(component, activator)]}
            else:
                self.runtime.deactivate(component, activator)
                held.discard((component, activator))
                self._grants.pop((component, activator), None)
                reply = {"ok": True}
            request.reply(json.dumps(reply).encode())
        except CogarchError as exc:  # an unknown component, a wiring problem
            request.reply_error(str(exc))
        except Exception as exc:  # noqa: BLE001 - a component that cannot be built fails the
            # request, not the host
            request.reply_error(f"activating '{component}' raised {exc!r}")
        finally:
            request.finish()

    def _release(self, run: Run, reason: str) -> None:
        held = self._held.pop(run, set())
        for component, activator in sorted(held):
            log.warning("activation host '%s': releasing %s of '%s': %s",
                        self.host, activator, component, reason)
            self.releases.append(Release(self.now, component, activator, reason))
            self.runtime.deactivate(component, activator)
            grant = self._grants.pop((component, activator), None)
            self._publish_event(component, "released", reason, activator, grant)
        with self._lock:
            self._heard.pop(run, None)

    def _on_runtime_event(self, event: Any) -> None:
        if event.kind not in ("failed", "deactivated", "activated"):
            return
        activators = self.runtime.activators(event.component)
        if any(a.startswith(REMOTE_PREFIX) for a in activators):
            self._publish_event(event.component, event.kind, event.detail)

    def _publish_event(self, component: str, kind: str, detail: str,
                       activator: str | None = None, grant: int | None = None) -> None:
        if self._handles:  # still on the network
            self.bus.publish(events_key(self.host, component), json.dumps(
                {"kind": kind, "detail": detail, "activator": activator, "grant": grant,
                 "run": self.bus.run_id}).encode())


class RemoteComponent(Component):
    """Stands in this runtime for a component that runs in another process.

    Add it under the real component's name before anything activates that name; components
    that depend on it then run unchanged, whether the real one is local or remote.

    Args:
        name: the component's name here (and, by default, in the host).
        host: process id of the process that runs it (its :class:`ActivationHost`).
        bus: the bus to that process.
        remote_name: the component's name in the host, when it differs.
        request_timeout: seconds to wait for the host to answer an activation.
        recovery_timeout: seconds a lost host may stay away before the stand-in fails
            (None: wait for it for ever; 0: fail as soon as it is lost).
        rate_hz: how often replies, events and heartbeats are handled.
        dependencies: local components activated with the stand-in.

    Attributes:
        remote_state: the real component's state as the host last reported it.
        link: ``connecting``, ``up`` (the host holds the activation) or ``lost``.
        host_run: run id of the host process that holds the activation.
        link_events: ``(time, "lost" | "restored", detail)``, in order.
    """

    rate_hz = 10.0

    def __init__(self, name: str, *, host: str, bus: Bus, remote_name: str | None = None,
                 request_timeout: float = 2.0, recovery_timeout: float | None = 30.0,
                 rate_hz: float | None = None,
                 dependencies: tuple[str, ...] | list[str] | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz, dependencies=dependencies)
        self.host = check_name(host, "host process id")
        self.bus = bus
        self.remote_name = check_name(remote_name or name, "component name")
        self.request_timeout = float(request_timeout)
        self.recovery_timeout = None if recovery_timeout is None else float(recovery_timeout)
        self.remote_state: str | None = None
        self.link = "connecting"
        self.host_run: str | None = None
        self._grant: Any = None
        self.link_events: list[tuple[float, str, str]] = []
        self._lock = threading.Lock()
        self._inbox: deque[tuple[int, str, Any]] = deque()
        self._generation = 0
        self._handles: list[Handle] = []
        self._beat_every = 0.5
        self._last_beat = -1e9
        self._host_runs: set[str] = set()
        self._answered = self._in_flight = False
        self._since = self._last_step = self._lost_at = 0.0

    @property
    def activator(self) -> str:
        """The activator name the host records for this stand-in."""
        return remote_activator(self.bus.process_id, self.bus.run_id, self.name)

    def on_activate(self) -> None:
        self._generation += 1
        generation = self._generation
        self._host_runs = set()
        self._answered = False
        self._in_flight = False
        self.link = "connecting"
        self.host_run = None
        self._since = self._last_step = time.monotonic()
        self.remote_state = None
        self._handles = [
            self.bus.subscribe(events_key(self.host, self.remote_name),
                               lambda key, payload: self._post(generation, "event", payload)),
            # The request goes once the host is seen: it may start after this process.
            self.bus.watch_tokens(process_token_expr(self.host),
                                  lambda key: self._post(generation, "host_seen", key),
                                  lambda key: self._post(generation, "host_lost", key)),
        ]
        self._beat()
        self.step()

    def step(self) -> None:
        now = time.monotonic()
        if now - self._last_step > self.request_timeout / 2:
            # This process was busy (a long activation elsewhere): that is not the host's delay.
            self._since += now - self._last_step
            self._lost_at += now - self._last_step
        self._last_step = now
        self._beat()
        with self._lock:
            items, self._inbox = list(self._inbox), deque()
        for generation, kind, value in items:
            if generation != self._generation or not self.active:
                continue
            reason = self._failure(kind, value)
            if reason is not None:
                self.fail(reason)
                return
        if self.link == "lost":
            if self.recovery_timeout is not None and \
                    time.monotonic() - self._lost_at >= self.recovery_timeout:
                self.fail(f"host process '{self.host}' of '{self.remote_name}' left the network "
                          f"and did not come back within {self.recovery_timeout:g} s")
                return
            if not self._host_runs:
                return
            self._since = time.monotonic()  # a host is back: ask it, and time that request
            self.link = "connecting"
        if self._answered:
            return
        if self._host_runs and not self._in_flight:
            self._send_activation()
        if time.monotonic() - self._since > self.request_timeout:
            self.fail(f"no activation host '{self.host}' answered within "
                      f"{self.request_timeout:g} s (is that process running, with an "
                      f"activation_host, on this network?)")

    def on_deactivate(self) -> None:
        self._generation += 1
        for handle in self._handles:
            handle.close()
        self._handles = []
        if self._host_runs:
            # Fire and forget: a host that is gone has released the activation anyway.
            self.bus.query(request_key(self.host), self._request("deactivate"),
                           on_reply=lambda key, payload: None, timeout=self.request_timeout)

    def _send_activation(self) -> None:
        generation = self._generation
        answered = [False]

        def on_reply(key: str, payload: bytes) -> None:
            answered[0] = True
            self._post(generation, "reply", payload)

        def on_error(message: str) -> None:
            answered[0] = True
            self._post(generation, "refused", message)

        def on_done() -> None:
            if not answered[0]:  # the host's queryable was not reachable yet: try again
                self._post(generation, "no_answer", None)

        self._in_flight = True
        self.bus.query(request_key(self.host), self._request("activate"), on_reply=on_reply,
                       on_error=on_error, on_done=on_done, timeout=self.request_timeout)

    # ------------------------------------------------------------------------ internals
    def _failure(self, kind: str, value: Any) -> str | None:
        where = f"'{self.remote_name}' on '{self.host}'"
        if kind == "host_seen":
            self._host_runs.add(parse_process_token(value)[1])
        elif kind == "no_answer":
            self._in_flight = False
        elif kind == "reply":
            try:
                reply = json.loads(value)
                lease = float(reply.get("lease", 2.0))
                state = reply.get("state")
                host_run = reply.get("run")
            except (ValueError, TypeError, AttributeError) as exc:
                return f"host '{self.host}' answered {where} with a malformed reply: {exc!r}"
            self._answered = True
            self._in_flight = False
            self._beat_every = max(0.05, min(lease, 60.0) / 4)
            self.remote_state = state if isinstance(state, str) else None
            self.host_run = host_run if isinstance(host_run, str) else None
            self._grant = reply.get("grant")
            if self.remote_state == ComponentState.FAILED.value:
                return f"remote component {where} failed: {reply.get('reason')}"
            restored = self.link_events and self.link_events[-1][1] == "lost"
            self.link = "up"
            if restored:
                self._tell("restored", f"re-activated on run {self.host_run} of '{self.host}'")
        elif kind == "refused":
            return f"host '{self.host}' refused to activate '{self.remote_name}': {value}"
        elif kind == "host_lost":
            run = parse_process_token(value)[1]
            self._host_runs.discard(run)
            if self.link == "lost" or (self.host_run is not None and run != self.host_run):
                return None  # another run of that name: not the one holding the activation
            if self.recovery_timeout == 0:
                return f"host process '{self.host}' of {where} left the network"
            self.link = "lost"
            self._answered = self._in_flight = False
            self.remote_state = None
            self._lost_at = time.monotonic()
            self._tell("lost", f"host process '{self.host}' of {where} left the network "
                               f"(died, restarted or cut off); waiting for it to come back")
        elif kind == "event":
            try:
                event = json.loads(value)
                event_kind, detail = event["kind"], event.get("detail")
            except (ValueError, TypeError, KeyError) as exc:
                log.warning("stand-in '%s': dropped a malformed event: %r", self.name, exc)
                return None
            if event_kind == "failed":
                self.remote_state = ComponentState.FAILED.value
                return f"remote component {where} failed: {detail}"
            if event_kind == "released" and event.get("activator") == self.activator:
                # Only a release of the activation held now counts: one sent for an earlier
                # grant (before a partition healed) may arrive after the new one.
                if self.link == "up" and event.get("grant") in (None, self._grant) \
                        and event.get("run") in (None, self.host_run):
                    return f"host '{self.host}' released {where}: {detail}"
                return None
            if event_kind in ("activated", "deactivated"):
                self.remote_state = (ComponentState.ACTIVE.value if event_kind == "activated"
                                     else ComponentState.INACTIVE.value)
        return None

    def _tell(self, kind: str, detail: str) -> None:
        """Record a lost / restored link and tell the activators that want to know."""
        self.link_events.append((self.now, kind, detail))
        log.warning("stand-in '%s': %s", self.name, detail)
        hook = "on_dependency_lost" if kind == "lost" else "on_dependency_restored"
        components = self.runtime.components
        for activator in self.runtime.activators(self.name):
            method = getattr(components.get(activator), hook, None)
            if method is not None:
                method(self.name, detail) if kind == "lost" else method(self.name)

    def _post(self, generation: int, kind: str, value: Any) -> None:
        with self._lock:
            self._inbox.append((generation, kind, value))

    def _beat(self) -> None:
        now = time.monotonic()
        if now - self._last_beat >= self._beat_every:
            self._last_beat = now
            self.bus.publish(f"{HEARTBEAT_PREFIX}/{self.bus.process_id}/{self.bus.run_id}", b"")

    def _request(self, op: str) -> bytes:
        return json.dumps({"op": op, "component": self.remote_name,
                           "process": self.bus.process_id, "run": self.bus.run_id,
                           "activator": self.name}).encode()


def serve_activations(runtime: Any, bus: Bus, *, lease: float = 2.0) -> ActivationHost:
    """Add and activate an :class:`ActivationHost` for ``runtime`` on ``bus``."""
    host = ActivationHost(bus, lease=lease)
    runtime.add(host)
    runtime.activate(host.name)
    return host


def place_remotely(runtime: Any, bus: Bus, placement: Mapping[str, str],
                   **options: Any) -> list[RemoteComponent]:
    """Stand in for each ``component -> host process`` of ``placement`` in ``runtime``."""
    return [runtime.add(RemoteComponent(name, host=host, bus=bus, **options))
            for name, host in placement.items()]
