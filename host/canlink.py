"""CanLink: the robot's nodes over any python-can bus.

* Frames are encoded and decoded with cantools from ``protocol/ringclimb.dbc``; safety frames
  are E2E protected on send and checked on receipt (length, CRC, counter); frames failing the
  check are counted in :attr:`CanLink.counters` and dropped.
* ``command()`` sends a HostCommand and waits for the node's CommandAck with the same Seq;
  ``param_get()``/``param_set()`` do the same with ParamRequest/ParamReply; ``status()`` answers
  from the node's heartbeats. Timeouts raise :class:`host.link.LinkTimeoutError`.
* A background thread receives; every decoded frame (see :mod:`host.telemetry`) goes to the
  listeners registered with :meth:`CanLink.add_listener`.

Bus selection follows python-can (:func:`open_bus`): explicit ``interface``/``channel`` and
keyword arguments, else python-can's configuration file and ``CAN_INTERFACE``/``CAN_CHANNEL``
environment, else the local hub (``socketcand`` at 127.0.0.1:29536, bus ``vcan0``).

Retries: a command or parameter request that is not answered within ``timeout / (retries+1)``
is sent again with the same Seq (and a fresh E2E counter). Nodes answer a repeated Seq by
repeating their answer without acting twice (protocol/README.md, "Requests").
"""

from __future__ import annotations

import contextlib
import functools
import logging
import random
import select
import socket
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

import can
from cantools.database.can import Database
from cantools.database.errors import EncodeError

from ringclimb.host.counters import CounterStore
from ringclimb.host.link import (
    Ack,
    CommandRefusedError,
    Link,
    LinkError,
    LinkTimeoutError,
    NodeStatus,
    ParamError,
    parse_command,
)
from ringclimb.host.params import PARAM_IDS, param_id
from ringclimb.host.telemetry import (
    CommandAck,
    Heartbeat,
    ParamReply,
    Status,
    Telemetry,
    TelemetryDecoder,
)
from ringclimb.protocol import (
    NODES,
    TARGET_ALL,
    E2EReceiver,
    E2ESender,
    Verdict,
    database,
    e2e_info,
    encode,
    protect,
)
from ringclimb.protocol.enums import Command, ParamOp, ParamStatus

log = logging.getLogger(__name__)

DEFAULT_HUB_HOST = "127.0.0.1"
DEFAULT_HUB_PORT = 29536
DEFAULT_CHANNEL = "vcan0"

_T = TypeVar("_T")


def resolve_bus_config(interface: str | None = None, channel: str | None = None, *,
                       host: str | None = None, port: int | None = None,
                       **kwargs: Any) -> dict[str, Any]:
    """The keyword arguments for ``can.Bus(ignore_config=True, ...)``, chosen the python-can way.

    Explicit arguments first, then python-can's configuration (its config file and the
    ``CAN_INTERFACE``/``CAN_CHANNEL``/``CAN_CONFIG`` environment), then the local hub.
    ``host``/``port`` are shortcuts for ``interface="socketcand"``. For socketcand the defaults
    are the local hub, bus ``vcan0`` and ``tcp_tune=True``.
    """
    given: dict[str, Any] = dict(kwargs)
    if host is not None or port is not None:
        interface = interface or "socketcand"
        given["host"] = host or DEFAULT_HUB_HOST
        given["port"] = port or DEFAULT_HUB_PORT
    if interface is not None:
        given["interface"] = interface
    if channel is not None:
        given["channel"] = channel
    try:
        config: dict[str, Any] = dict(can.util.load_config(config=given))
    except can.CanInterfaceNotImplementedError:
        if given.get("interface") is not None:
            raise
        config = dict(given, interface="socketcand")  # nothing configured anywhere
    if config["interface"] == "socketcand":
        for key, default in (("host", DEFAULT_HUB_HOST), ("port", DEFAULT_HUB_PORT),
                             ("channel", DEFAULT_CHANNEL), ("tcp_tune", True)):
            if config.get(key) is None:
                config[key] = default
    return config


def open_bus(interface: str | None = None, channel: str | None = None, *,
             host: str | None = None, port: int | None = None, **kwargs: Any) -> can.BusABC:
    """A python-can bus chosen as :func:`resolve_bus_config` says."""
    config = resolve_bus_config(interface, channel, host=host, port=port, **kwargs)
    if config["interface"] == "socketcand":
        # python-can retries a refused connection for 10 s, logging each try: ask once first
        address = (str(config["host"]), int(config["port"]))
        greeting_check(address, timeout=2.0)
        # python-can warns for every read that splits a message: routine on a busy bus
        logging.getLogger("can.interfaces.socketcand").setLevel(logging.ERROR)
    log.debug("opening bus %s", config)
    return can.Bus(ignore_config=True, **config)


def greeting_check(address: tuple[str, int], timeout: float = 2.0) -> None:
    """Raise ConnectionError unless a socketcand server greets (``< hi >``) within ``timeout``:
    python-can waits for the greeting without a time limit, so a port where something else
    listens would hang every command."""
    where = f"{address[0]}:{address[1]}"
    try:
        with socket.create_connection(address, timeout=timeout) as s:
            deadline = time.monotonic() + timeout
            got = b""
            while b">" not in got:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise ConnectionError(f"{where} is not a socketcand server (no greeting "
                                          f"within {timeout:g} s)")
                s.settimeout(left)
                chunk = s.recv(64)
                if not chunk:
                    break
                got += chunk
    except TimeoutError:
        raise ConnectionError(f"{where} is not a socketcand server (no greeting within "
                              f"{timeout:g} s)") from None
    except OSError as exc:
        raise ConnectionError(f"no socketcand server at {where} ({exc}); "
                              "start one with `ringclimb hub`") from exc
    if not got.replace(b" ", b"").startswith(b"<hi>"):
        raise ConnectionError(f"{where} is not a socketcand server (it said {got[:32]!r})")


def bus_key(config: Mapping[str, Any]) -> str:
    """The name of a bus for the persisted alive counters."""
    if config.get("interface") == "socketcand":
        return f"socketcand:{config.get('host')}:{config.get('port')}:{config.get('channel')}"
    return f"{config.get('interface')}:{config.get('channel')}"


def bus_peer_closed(bus: can.BusABC) -> bool:
    """True when ``bus`` is a socketcand bus whose server has closed the connection.

    python-can's socketcand bus does not notice end-of-stream: its ``recv`` then spins until
    its timeout and returns None. This peeks at the bus's socket (a private attribute of
    python-can's class; other bus types answer False).
    """
    sock = getattr(bus, "_SocketCanDaemonBus__socket", None)
    if not isinstance(sock, socket.socket):
        return False
    try:
        if sock.fileno() < 0:
            return True
        readable, _, _ = select.select([sock], [], [], 0)
        if not readable:
            return False
        return sock.recv(1, socket.MSG_PEEK | socket.MSG_DONTWAIT) == b""
    except BlockingIOError:
        return False
    except OSError:
        return True


@dataclass
class LinkCounters:
    """What the receive thread saw."""

    received: int = 0
    rejected_e2e: int = 0
    undecodable: int = 0
    unknown_id: int = 0


class CanLink(Link):
    """The nodes over CAN. ``CanLink.open(...)`` takes :func:`open_bus` arguments."""

    def __init__(self, bus: can.BusABC, *, db: Database | None = None, owns_bus: bool = True,
                 param_ids: Mapping[str, int] | None = None, retries: int = 1,
                 heartbeat_max_age_s: float = 0.5, counters: CounterStore | None = None,
                 reopen: Callable[[], can.BusABC] | None = None,
                 reconnect_s: float = 0.5) -> None:
        """``counters``: persisted E2E alive counters (:mod:`host.counters`; None: this
        process's own, from 0).  ``reopen``: how to open the bus again when its server goes
        away (the link then reconnects every ``reconnect_s`` until closed)."""
        self.bus = bus
        self._counter_store = counters
        self._reopen = reopen
        self.reconnect_s = reconnect_s
        self.reconnects = 0
        self.db = db or database()
        self.counters = LinkCounters()
        self.retries = max(0, retries)
        self.heartbeat_max_age_s = heartbeat_max_age_s
        self._owns_bus = owns_bus
        self._param_ids = dict(PARAM_IDS if param_ids is None else param_ids)
        self._decoder = TelemetryDecoder(self.db)
        self._e2e_rx = E2EReceiver(self.db)
        self._e2e_tx = E2ESender(self.db)
        self._cond = threading.Condition()
        self._tx_lock = threading.Lock()
        self._seq = random.randrange(256)
        self._pending_acks: dict[tuple[int, int], Ack | None] = {}
        self._pending_params: dict[tuple[int, int], ParamReply | None] = {}
        self._heartbeats: dict[int, tuple[Heartbeat, float]] = {}
        self._status: dict[int, tuple[Status, float]] = {}
        self._listeners: list[Callable[[Telemetry], None]] = []
        self._stop = threading.Event()
        self._dead: str | None = None
        self._thread = threading.Thread(target=self._rx_loop, name="canlink-rx", daemon=True)
        self._thread.start()

    @classmethod
    def open(cls, interface: str | None = None, channel: str | None = None, *,
             host: str | None = None, port: int | None = None, link_kwargs: Mapping[str, Any]
             | None = None, **bus_kwargs: Any) -> CanLink:
        config = resolve_bus_config(interface, channel, host=host, port=port, **bus_kwargs)
        bus = open_bus(**config)
        kwargs: dict[str, Any] = {"counters": CounterStore(bus_key(config)),
                                  "reopen": lambda: open_bus(**config)}
        kwargs.update(link_kwargs or {})
        return cls(bus, **kwargs)

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(2.0)
        if self._owns_bus:
            try:
                self.bus.shutdown()
            except can.CanError as exc:  # pragma: no cover - shutdown errors are not actionable
                log.debug("bus shutdown: %s", exc)

    @property
    def alive(self) -> bool:
        """False once the receive side found the bus gone."""
        return self._dead is None and not self._stop.is_set()

    def add_listener(self, callback: Callable[[Telemetry], None]) -> None:
        """Call ``callback(obj)`` (in the receive thread) for every decoded frame or set."""
        with self._cond:
            self._listeners.append(callback)

    def remove_listener(self, callback: Callable[[Telemetry], None]) -> None:
        with self._cond:
            if callback in self._listeners:
                self._listeners.remove(callback)

    def wait_for(self, predicate: Callable[[Telemetry], bool], timeout: float) -> Telemetry:
        """The first telemetry object received from now on that satisfies ``predicate``."""
        found: list[Telemetry] = []
        event = threading.Event()

        def listener(obj: Telemetry) -> None:
            if not found and predicate(obj):
                found.append(obj)
                event.set()

        self.add_listener(listener)
        try:
            if not event.wait(timeout):
                raise LinkTimeoutError(f"nothing matching within {timeout} s")
        finally:
            self.remove_listener(listener)
        return found[0]

    # ------------------------------------------------------------------ sending
    def send(self, msg_name: str, signals: Mapping[str, int]) -> bytes:
        """Encode (and E2E protect, when the message is protected) and send one frame."""
        msg = self.db.get_message_by_name(msg_name)
        try:
            if e2e_info(msg, self.db) is not None:
                with self._tx_lock:
                    if self._counter_store is not None:
                        last = self._e2e_tx._counters.get(msg_name, -1)
                        counter = self._counter_store.next(msg_name, last)
                        data = protect(msg_name, signals, counter, self.db)
                        self._e2e_tx._counters[msg_name] = counter
                    else:
                        data = self._e2e_tx.protect(msg_name, signals)
            else:
                data = encode(msg_name, signals, self.db)
        except EncodeError as exc:
            raise ValueError(f"{msg_name}: {exc}") from exc
        self._check_alive()
        frame = can.Message(arbitration_id=msg.frame_id, is_extended_id=False, data=data)
        with self._tx_lock:
            try:
                self.bus.send(frame)
            except (can.CanError, OSError) as exc:
                raise LinkError(f"send failed: {exc}") from exc
        return data

    def _check_alive(self) -> None:
        if self._dead is not None:
            raise LinkError(f"bus gone: {self._dead}")
        if self._stop.is_set():
            raise LinkError("link closed")

    def _next_seq(self) -> int:
        with self._cond:
            self._seq = (self._seq + 1) & 0xFF
            return self._seq

    # ------------------------------------------------------------------ requests
    def command(self, node: int, cmd: Command | str, arg: int = 0, timeout: float = 1.0,
                check: bool = True) -> Ack:
        if node not in NODES:
            raise ValueError(f"node must be one of {NODES} (use command_all for all)")
        acks = self._command(node, parse_command(cmd), arg, timeout, (node,))
        ack = acks[node]
        if check and not ack.ok:
            raise CommandRefusedError(ack)
        return ack

    def command_all(self, cmd: Command | str, arg: int = 0, timeout: float = 1.0,
                    nodes: Iterable[int] = NODES, check: bool = True) -> dict[int, Ack]:
        """Broadcast a command (Target ALL) and collect every node's acknowledgement."""
        acks = self._command(TARGET_ALL, parse_command(cmd), arg, timeout, tuple(nodes))
        if check:
            for ack in acks.values():
                if not ack.ok:
                    raise CommandRefusedError(ack)
        return acks

    def _command(self, target: int, cmd: Command, arg: int, timeout: float,
                 expect: tuple[int, ...]) -> dict[int, Ack]:
        seq = self._next_seq()
        keys = [(n, seq) for n in expect]
        signals = {"Target": target, "Command": int(cmd), "Seq": seq, "Arg": arg}
        with self._cond:
            for key in keys:
                self._pending_acks[key] = None
        try:
            got = self._request(lambda: self.send("HostCommand", signals), self._pending_acks,
                                keys, timeout)
        finally:
            with self._cond:
                for key in keys:
                    self._pending_acks.pop(key, None)
        missing = [k[0] for k in keys if k not in got]
        if missing:
            raise LinkTimeoutError(f"no acknowledgement of {cmd.name} (seq {seq}) from node(s) "
                              f"{', '.join(map(str, missing))} within {timeout:g} s")
        return {k[0]: v for k, v in got.items()}

    def _request(self, send: Callable[[], object], pending: dict[tuple[int, int], _T | None],
                 keys: list[tuple[int, int]], timeout: float) -> dict[tuple[int, int], _T]:
        """Send (and resend) until every key has an answer or the timeout is over."""
        attempts = 1 + self.retries
        deadline = time.monotonic() + timeout
        for attempt in range(attempts):
            send()
            slot_end = min(deadline, time.monotonic() + timeout / attempts)
            if attempt == attempts - 1:
                slot_end = deadline
            with self._cond:
                while True:
                    done = {k: v for k in keys if (v := pending.get(k)) is not None}
                    if len(done) == len(keys):
                        return done
                    remaining = slot_end - time.monotonic()
                    if remaining <= 0 or self._dead is not None:
                        break
                    self._cond.wait(remaining)
            self._check_alive()
        with self._cond:
            return {k: v for k in keys if (v := pending.get(k)) is not None}

    def _param(self, node: int, op: ParamOp, param: int | str, value: int,
               timeout: float) -> int:
        if node not in NODES:
            raise ValueError(f"node must be one of {NODES}")
        try:
            pid = param_id(param, self._param_ids)
        except KeyError as exc:
            raise ParamError(node, param, ParamStatus.UNKNOWN_ID) from exc
        seq = self._next_seq()
        key = (node, seq)
        signals = {"Target": node, "Op": int(op), "Seq": seq, "ParamId": pid, "Value": value}
        with self._cond:
            self._pending_params[key] = None
        try:
            got = self._request(lambda: self.send("ParamRequest", signals),
                                self._pending_params, [key], timeout)
        finally:
            with self._cond:
                self._pending_params.pop(key, None)
        reply = got.get(key)
        if reply is None:
            raise LinkTimeoutError(f"no reply from node {node} to {op.name} of parameter {param} "
                              f"within {timeout:g} s")
        if reply.status is not ParamStatus.OK:
            raise ParamError(node, param, reply.status)
        return reply.value

    def param_get(self, node: int, param: int | str, timeout: float = 1.0) -> int:
        return self._param(node, ParamOp.GET, param, 0, timeout)

    def param_set(self, node: int, param: int | str, value: int, timeout: float = 1.0) -> int:
        return self._param(node, ParamOp.SET, param, value, timeout)

    def param_list(self, node: int, timeout: float = 1.0,
                   limit: int = 256) -> list[tuple[int, int]]:
        """(id, value) of every parameter, enumerated with GET_BY_INDEX until UNKNOWN_ID."""
        out: list[tuple[int, int]] = []
        for index in range(limit):
            seq = self._next_seq()
            key = (node, seq)
            signals = {"Target": node, "Op": int(ParamOp.GET_BY_INDEX), "Seq": seq,
                       "ParamId": index, "Value": 0}
            with self._cond:
                self._pending_params[key] = None
            try:
                got = self._request(functools.partial(self.send, "ParamRequest", signals),
                                    self._pending_params, [key], timeout)
            finally:
                with self._cond:
                    self._pending_params.pop(key, None)
            reply = got.get(key)
            if reply is None:
                raise LinkTimeoutError(f"no reply from node {node} to parameter index {index}")
            if reply.status is ParamStatus.UNKNOWN_ID:
                break
            if reply.status is not ParamStatus.OK:
                raise ParamError(node, index, reply.status)
            out.append((reply.param_id, reply.value))
        return out

    def status(self, node: int, timeout: float = 1.0) -> NodeStatus:
        if node not in NODES:
            raise ValueError(f"node must be one of {NODES}")
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                entry = self._heartbeats.get(node)
                now = time.monotonic()
                if entry is not None and now - entry[1] <= self.heartbeat_max_age_s:
                    break
                remaining = deadline - now
                if remaining <= 0 or self._dead is not None:
                    raise LinkTimeoutError(f"no heartbeat from node {node} within {timeout:g} s")
                self._cond.wait(remaining)
            hb, t_hb = entry
            st_entry = self._status.get(node)
        st = st_entry[0] if st_entry is not None and now - st_entry[1] < 2.5 else None
        return NodeStatus(
            node=node, state=hb.state, role=hb.role, clamp=hb.clamp, faults=hb.faults,
            free=hb.free, sim_clock=hb.sim_clock, uptime_s=hb.uptime_s,
            interval=hb.interval_low,
            rejected=st.rejected if st is not None else hb.rejected_low,
            rx_frames=st.rx_frames if st is not None else None,
            last_reject=st.last_reject if st is not None else None,
            age_s=now - t_hb,
        )

    # ------------------------------------------------------------------ receiving
    def _rx_loop(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self.bus.recv(0.1)
            except (can.CanError, OSError, ValueError) as exc:
                if self._stop.is_set():
                    break
                self._die(f"receive failed: {exc}")
                if self._reconnect():
                    continue
                break
            if msg is None:
                if bus_peer_closed(self.bus):
                    self._die("connection closed by the bus server")
                    if self._reconnect():
                        continue
                    break
                continue
            try:
                self._handle(msg)
            except Exception:  # a listener's bug must not kill the receive thread
                log.exception("error handling frame %s", msg)

    def _reconnect(self) -> bool:
        """Open the bus again (every ``reconnect_s``) until it works or the link is closed."""
        if self._reopen is None:
            return False
        old = self.bus
        with contextlib.suppress(Exception):
            old.shutdown()
        while not self._stop.wait(self.reconnect_s):
            try:
                bus = self._reopen()
            except (ConnectionError, can.CanError, OSError) as exc:
                log.debug("reconnect failed: %s", exc)
                continue
            with self._tx_lock:
                self.bus = bus
            with self._cond:
                self._dead = None
                self._heartbeats.clear()
                self._cond.notify_all()
            self.reconnects += 1
            log.warning("CAN link: reconnected to the bus")
            return True
        return False

    def _die(self, why: str) -> None:
        log.error("CAN link: %s", why)
        with self._cond:
            self._dead = why
            self._cond.notify_all()

    def _handle(self, msg: can.Message) -> None:
        if msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id:
            self.counters.unknown_id += 1
            return
        self.counters.received += 1
        frame_id = msg.arbitration_id
        data = bytes(msg.data)
        verdict = self._e2e_rx.receive((frame_id, data))
        if not verdict.accepted:
            if verdict is Verdict.UNKNOWN_ID:
                self.counters.unknown_id += 1
            else:
                self.counters.rejected_e2e += 1
                log.debug("rejected 0x%03X %s: %s", frame_id, data.hex(), verdict.value)
            return
        try:
            objs = self._decoder.decode(frame_id, data, msg.timestamp)
        except KeyError:
            self.counters.unknown_id += 1
            return
        except Exception as exc:  # cantools DecodeError, ValueError (value outside its table)
            self.counters.undecodable += 1
            log.debug("undecodable 0x%03X %s: %s", frame_id, data.hex(), exc)
            return
        for obj in objs:
            self._dispatch(obj)

    def _dispatch(self, obj: Telemetry) -> None:
        now = time.monotonic()
        with self._cond:
            if isinstance(obj, Heartbeat):
                self._heartbeats[obj.node] = (obj, now)
                self._cond.notify_all()
            elif isinstance(obj, Status):
                self._status[obj.node] = (obj, now)
            elif isinstance(obj, CommandAck):
                key = (obj.node, obj.seq)
                if key in self._pending_acks:
                    self._pending_acks[key] = Ack(obj.node, obj.seq, obj.command, obj.result,
                                                  obj.state, obj.detail)
                    self._cond.notify_all()
            elif isinstance(obj, ParamReply):
                key = (obj.node, obj.seq)
                if key in self._pending_params:
                    self._pending_params[key] = obj
                    self._cond.notify_all()
            listeners = list(self._listeners)
        for listener in listeners:
            listener(obj)
