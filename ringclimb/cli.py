"""The ``ringclimb`` command line (``python -m ringclimb``).

This is the one module that uses both the host library (:mod:`ringclimb.host`: the bus, the
nodes, the consoles) and the harness (:mod:`ringclimb.hil`: the hub, ``sim``, ``soak``).

Subcommands are added by *registrars*: functions ``register(subparsers)`` that add one or more
subparsers and set ``func`` (``func(args) -> int`` is the exit code). :data:`REGISTRARS` lists
this module's; :data:`OPTIONAL_REGISTRARS` names ``module:function`` registrars that are used
when their module exists (e.g. ``ringclimb.host.node:register`` for ``ringclimb node``), so other
modules add subcommands without editing this file.

Exit codes: 0 success, 1 refused or failed (the node said no), 2 usage, 3 no answer / no bus.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import can

from ringclimb import __version__
from ringclimb.host.canlink import (
    DEFAULT_CHANNEL,
    DEFAULT_HUB_HOST,
    DEFAULT_HUB_PORT,
    CanLink,
    open_bus,
)
from ringclimb.host.link import CommandRefusedError, LinkError, LinkTimeoutError, ParamError
from ringclimb.host.params import param_name
from ringclimb.protocol import NODES
from ringclimb.protocol.enums import Command

log = logging.getLogger(__name__)

Subparsers = Any  # argparse's _SubParsersAction is private; this is what registrars receive
Registrar = Callable[[Subparsers], None]

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_NO_ANSWER = 0, 1, 2, 3

OPTIONAL_REGISTRARS: tuple[str, ...] = (
    "ringclimb.host.node:register",
    "ringclimb.host.console:register",
    "ringclimb.host.seriallink:register",
    "ringclimb.hil.sim.simulation:register",
    "ringclimb.hil.campaign.soak:register",
    "ringclimb.hil.campaign.sweep:register",
)


# ---------------------------------------------------------------------- bus arguments
def _kv(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, not {text!r}")
    key, value = text.split("=", 1)
    return key.replace("-", "_"), can.util.cast_from_string(value)


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    """python-can bus selection (as its own tools), plus --host/--port for the hub."""
    g = parser.add_argument_group(
        "bus", "python-can conventions: -i/-c or its config file / CAN_INTERFACE, CAN_CHANNEL; "
        f"nothing given = the local hub (socketcand {DEFAULT_HUB_HOST}:{DEFAULT_HUB_PORT}, "
        f"bus {DEFAULT_CHANNEL})")
    g.add_argument("-i", "--interface", default=None, help="python-can interface")
    g.add_argument("-c", "--channel", default=None, help="channel (socketcand: the bus name)")
    g.add_argument("--host", default=None, help="hub host (implies -i socketcand)")
    g.add_argument("--port", type=int, default=None, help="hub port (implies -i socketcand)")
    g.add_argument("--bus-kwargs", nargs="+", type=_kv, default=[], metavar="KEY=VALUE",
                   help="more keyword arguments for can.Bus()")


def bus_from_args(args: argparse.Namespace) -> can.BusABC:
    return open_bus(args.interface, args.channel, host=args.host, port=args.port,
                    **dict(args.bus_kwargs))


def link_from_args(args: argparse.Namespace) -> CanLink:
    return CanLink(bus_from_args(args), retries=args.retries)


def _add_link_arguments(parser: argparse.ArgumentParser) -> None:
    add_bus_arguments(parser)
    parser.add_argument("--timeout", type=float, default=1.0, help="seconds to wait for answers")
    parser.add_argument("--retries", type=int, default=1, help="resends before giving up")


def _with_link(func: Callable[[CanLink, argparse.Namespace], int]) -> Callable[
        [argparse.Namespace], int]:
    def run(args: argparse.Namespace) -> int:
        try:
            link = link_from_args(args)
        except (can.CanError, OSError, ValueError, TimeoutError) as exc:
            print(f"ringclimb: cannot open the bus: {exc}", file=sys.stderr)
            return EXIT_NO_ANSWER
        try:
            return func(link, args)
        except LinkTimeoutError as exc:
            print(f"ringclimb: {exc}", file=sys.stderr)
            return EXIT_NO_ANSWER
        except (CommandRefusedError, ParamError) as exc:
            print(f"ringclimb: {exc}", file=sys.stderr)
            return EXIT_FAIL
        except LinkError as exc:
            print(f"ringclimb: {exc}", file=sys.stderr)
            return EXIT_NO_ANSWER
        finally:
            link.close()
    return run


# ---------------------------------------------------------------------- hub
def register_hub(sub: Subparsers) -> None:
    from ringclimb.hil.bus import hub
    p = sub.add_parser("hub", help="run the virtual CAN hub (socketcand protocol)",
                       description=(hub.__doc__ or "").split("\n\n")[0])
    hub.add_arguments(p)
    p.set_defaults(func=hub.run)


# ---------------------------------------------------------------------- monitor
def _run_monitor(args: argparse.Namespace) -> int:
    from ringclimb.host.monitor import BusClosedError, Monitor, MonitorOptions

    try:
        bus = bus_from_args(args)
    except (can.CanError, OSError, ValueError, TimeoutError) as exc:
        print(f"ringclimb: cannot open the bus: {exc}", file=sys.stderr)
        return EXIT_NO_ANSWER
    opts = MonitorOptions(raw=args.raw, sets=not args.no_sets, only=tuple(args.only),
                          hide_sim=args.hide_sim, count=args.count, duration_s=args.duration)
    mon = Monitor(bus, sys.stdout, opts)
    try:
        mon.run()
    except KeyboardInterrupt:
        pass
    except BusClosedError as exc:
        print(f"ringclimb: {exc}", file=sys.stderr)
        return EXIT_NO_ANSWER
    except BrokenPipeError:  # e.g. piped into head
        pass
    finally:
        bus.shutdown()
    return EXIT_OK


def register_monitor(sub: Subparsers) -> None:
    p = sub.add_parser("monitor", help="live decoded view of the bus",
                       description="Print every frame decoded with the DBC (Ctrl-C to stop).")
    add_bus_arguments(p)
    p.add_argument("--raw", action="store_true", help="also print payload bytes")
    p.add_argument("--no-sets", action="store_true", help="no telemetry set summaries")
    p.add_argument("--only", action="append", default=[], metavar="PATTERN",
                   help="only messages whose name matches (fnmatch, repeatable)")
    p.add_argument("--hide-sim", action="store_true", help="hide simulation I/O (0x700-0x7EF)")
    p.add_argument("--count", type=int, default=None, help="stop after N frames")
    p.add_argument("--duration", type=float, default=None, help="stop after S seconds")
    p.set_defaults(func=_run_monitor)


# ---------------------------------------------------------------------- status and params
def _nodes(arg: int | None) -> Iterable[int]:
    return NODES if arg is None else (arg,)


def _status(link: CanLink, args: argparse.Namespace) -> int:
    code = EXIT_OK
    for node in _nodes(args.node):
        try:
            st = link.status(node, args.timeout)
        except LinkTimeoutError as exc:
            print(f"node {node}: no answer ({exc})")
            code = EXIT_NO_ANSWER
            continue
        print(st.summary())
    return code


def register_status(sub: Subparsers) -> None:
    p = sub.add_parser("status", help="node state, role, clamp, faults (from heartbeats)")
    _add_link_arguments(p)
    p.add_argument("--node", type=int, choices=NODES, default=None, help="default: both")
    p.set_defaults(func=_with_link(_status))


def _param(link: CanLink, args: argparse.Namespace) -> int:
    if args.param_cmd == "get":
        value = link.param_get(args.node, args.name, args.timeout)
        print(f"{args.name} = {value}")
    elif args.param_cmd == "set":
        value = link.param_set(args.node, args.name, args.value, args.timeout)
        print(f"{args.name} = {value}")
    else:
        for pid, value in link.param_list(args.node, args.timeout):
            print(f"{param_name(pid)} = {value}  (id {pid})")
    return EXIT_OK


def register_param(sub: Subparsers) -> None:
    p = sub.add_parser("param", help="get, set or list node parameters over CAN")
    psub = p.add_subparsers(dest="param_cmd", required=True)
    for name, helptext in (("get", "read a parameter"), ("set", "write a parameter"),
                           ("list", "every parameter of a node")):
        q = psub.add_parser(name, help=helptext)
        _add_link_arguments(q)
        q.add_argument("--node", type=int, choices=NODES, default=1, help="default: 1")
        if name != "list":
            q.add_argument("name", help="parameter name (or numeric id)")
        if name == "set":
            q.add_argument("value", type=int, help="new value (integer, in the name's unit)")
        q.set_defaults(func=_with_link(_param))


# ---------------------------------------------------------------------- motion commands
def _motion(link: CanLink, args: argparse.Namespace) -> int:
    cmd: Command = args.command
    arg = int(getattr(args, "mm", 0) or 0)
    if args.node is None:
        acks = link.command_all(cmd, arg, args.timeout)
        for node in sorted(acks):
            print(f"node {node}: {cmd.name} {acks[node].result.name}, "
                  f"state {acks[node].state.name}")
    else:
        ack = link.command(args.node, cmd, arg, args.timeout)
        print(f"node {ack.node}: {cmd.name} {ack.result.name}, state {ack.state.name}")
    return EXIT_OK


def register_motion(sub: Subparsers) -> None:
    specs: tuple[tuple[Command, str, bool, int | None], ...] = (
        (Command.CLIMB, "climb MM millimetres", True, 1),
        (Command.DESCEND, "descend MM millimetres", True, 1),
        (Command.STOP, "stop moving (all nodes unless --node)", False, None),
        (Command.HOME, "return to the start by replaying the clamped poses", False, 1),
        (Command.ESTOP, "emergency stop (all nodes unless --node)", False, None),
        (Command.RESUME, "leave STOPPED/ESTOP (all nodes unless --node)", False, None),
    )
    for cmd, helptext, takes_mm, default_node in specs:
        p = sub.add_parser(cmd.name.lower(), help=helptext)
        _add_link_arguments(p)
        if takes_mm:
            p.add_argument("mm", type=int, help="distance in mm (> 0)")
        p.add_argument("--node", type=int, choices=NODES, default=default_node,
                       help=f"default: {'all' if default_node is None else default_node}")
        p.set_defaults(func=_with_link(_motion), command=cmd)


REGISTRARS: tuple[Registrar, ...] = (
    register_hub,
    register_monitor,
    register_status,
    register_param,
    register_motion,
)


def _optional_registrars(names: Iterable[str]) -> list[Registrar]:
    found: list[Registrar] = []
    for spec in names:
        module_name, func_name = spec.split(":", 1)
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue
            raise
        register = getattr(module, func_name, None)
        if callable(register):
            found.append(register)
    return found


def build_parser(registrars: Iterable[Registrar] | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ringclimb",
                                     description="Drive and inspect the ringclimb robot.")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more logging")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="subcommand", required=True, metavar="COMMAND")
    if registrars is None:
        registrars = [*REGISTRARS, *_optional_registrars(OPTIONAL_REGISTRARS)]
    for register in registrars:
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.subcommand != "hub":  # the hub sets up its own logging
        level = logging.WARNING - 10 * min(args.verbose, 2)
        logging.basicConfig(level=level, format="%(name)s: %(message)s")
    try:
        code = args.func(args)
    except KeyboardInterrupt:
        return 130
    return int(code)


if __name__ == "__main__":
    sys.exit(main())
