"""The ``ringclimb`` command line (``python -m ringclimb``).

This is the one module that uses both the host library (ringclimb.host: the bus, the nodes, the
consoles) and the harness (ringclimb.hil: the hub, ``sim``, ``soak``).

Subcommands are added by *registrars*: functions ``register(subparsers)`` that add one or more
subparsers and set ``func`` (``func(args) -> int`` is the exit code) and optionally ``validate``
(``validate(args) -> str | None``: what is wrong with the arguments, checked before ``func``
sends or starts anything). :data:`REGISTRARS` lists this module's; :data:`OPTIONAL_REGISTRARS`
names ``module:function`` registrars that are used when their module exists (e.g.
``ringclimb.host.node:register`` for ``ringclimb node``), so other modules add subcommands without
editing this file. A registrar whose module needs an extra that is not installed (numpy for
``sim``) gets, for each command of :data:`EXTRA_COMMANDS`, a command that says which extra to
install.

Every parser is a :class:`CliParser`: plain-text help with each option's default, an example
per command (:data:`EXAMPLES`), and a usage error in one line (exit code 2).

Exit codes: 0 success, 1 refused or failed (the node said no), 2 usage (nothing was sent),
3 no answer / no bus.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import importlib.metadata
import logging
import re
import sys
import textwrap
from collections.abc import Callable, Iterable, Sequence
from typing import Any, NoReturn

import can

from ringclimb import __version__
from ringclimb.host.canlink import (
    DEFAULT_CHANNEL,
    DEFAULT_HUB_HOST,
    DEFAULT_HUB_PORT,
    CanLink,
    open_bus,
)
from ringclimb.host.cliargs import non_negative_int, port_number, positive_float, positive_int
from ringclimb.host.link import (
    CLIMB_MAX_MM,
    CommandRefusedError,
    LinkError,
    LinkTimeoutError,
    ParamError,
)
from ringclimb.host.params import PARAM_IDS, param_name
from ringclimb.protocol import NODES
from ringclimb.protocol.enums import Command
from ringclimb.protocol.params import param_table

log = logging.getLogger(__name__)

Subparsers = Any  # argparse's _SubParsersAction is private; this is what registrars receive
Registrar = Callable[[Subparsers], None]

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_NO_ANSWER = 0, 1, 2, 3

OPTIONAL_REGISTRARS: tuple[str, ...] = (
    "ringclimb.host.node:register",
    "ringclimb.host.console:register",
    "ringclimb.host.seriallink:register",
    "ringclimb.host.doctor:register",
    "ringclimb.hil.sim.simulation:register",
    "ringclimb.hil.campaign.soak:register",
    "ringclimb.hil.campaign.sweep:register",
)

#: the commands an optional registrar adds, for when its module needs an extra that is missing
EXTRA_COMMANDS: dict[str, tuple[tuple[str, str], ...]] = {
    "ringclimb.hil.sim.simulation": (("sim", "run a scenario in the loop (plant + firmware "
                                             "nodes)"),),
    "ringclimb.hil.campaign.soak": (("soak", "randomised climbs with random faults: the "
                                             "safety soak"),),
    "ringclimb.hil.campaign.sweep": (("sweep", "parameter sweeps: scenarios x seeds x "
                                               "values"),),
}

#: an example for each command's help (``prog`` of its parser → command line)
EXAMPLES: dict[str, str] = {
    "ringclimb": "ringclimb status",
    "ringclimb hub": "ringclimb hub --log hub.log",
    "ringclimb monitor": "ringclimb monitor --hide-sim --duration 10",
    "ringclimb status": "ringclimb status --node 1",
    "ringclimb param": "ringclimb param get --node 1 step_um",
    "ringclimb param get": "ringclimb param get --node 1 step_um",
    "ringclimb param set": "ringclimb param set --node 1 step_um 25000",
    "ringclimb param list": "ringclimb param list --node 2",
    "ringclimb climb": "ringclimb climb 300",
    "ringclimb descend": "ringclimb descend 300",
    "ringclimb stop": "ringclimb stop",
    "ringclimb home": "ringclimb home",
    "ringclimb estop": "ringclimb estop",
    "ringclimb resume": "ringclimb resume",
    "ringclimb sweep": "ringclimb sweep hil/campaigns/centring-sweep.toml --out build/sweep",
    "ringclimb node": "ringclimb node --socketcan vcan0",
    "ringclimb console": "ringclimb console /dev/pts/3",
    "ringclimb doctor": "ringclimb doctor",
    "ringclimb sim": "ringclimb sim straight_tube --height 300 --out build/sim",
    "ringclimb soak": "ringclimb soak --runs 20 --seed 1",
}


# ---------------------------------------------------------------------- parsers
_RE_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`~?([^`<]+?)(?:\s*<[^>]*>)?`")
_RE_LITERAL = re.compile(r"``([^`]+)``")
_RE_TICKS = re.compile(r"`([^`]+)`")
_RE_LONE_PERCENT = re.compile(r"(?<!%)%(?![(%])")


def plain(text: str) -> str:
    """Help text without reStructuredText markup: ``x`` and :role:`x` become x."""
    text = _RE_ROLE.sub(r"\1", text)
    text = _RE_LITERAL.sub(r"\1", text)
    text = _RE_TICKS.sub(r"\1", text)
    return text.replace("\\ ", "")


class HelpFormatter(argparse.HelpFormatter):
    """Plain text: paragraphs wrapped, indented blocks and lists kept as written; every option's
    default in its help."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(plain(text))

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        out = []
        for para in re.split(r"\n\s*\n", text.strip("\n")):
            lines = para.splitlines()
            if any(line[:1].isspace() or line.lstrip()[:2] in ("* ", "- ", "| ", "==")
                   for line in lines):
                out.append("\n".join(indent + line for line in lines))
            else:
                out.append(textwrap.fill(" ".join(para.split()), width, initial_indent=indent,
                                         subsequent_indent=indent, break_on_hyphens=False))
        return "\n\n".join(out)

    def _get_help_string(self, action: argparse.Action) -> str:
        text = _RE_LONE_PERCENT.sub("%%", plain(action.help or ""))
        default = action.default
        if ("%(default)" in text or "default" in text or default is None or default is False
                or default is True or default == argparse.SUPPRESS or default == []):
            return text
        if action.option_strings or action.nargs in (argparse.OPTIONAL, argparse.ZERO_OR_MORE):
            text += " (default: %(default)s)"
        return text


class CliParser(argparse.ArgumentParser):
    """A parser of the command line: plain-text help, usage errors in one line (exit 2)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["formatter_class"] = HelpFormatter
        super().__init__(*args, **kwargs)
        self.register("action", "parsers", _SubParsers)

    def error(self, message: str) -> NoReturn:
        text = " ".join(message.split())
        self.exit(2, f"{self.prog}: {text} (see {self.prog} --help)\n")


class _SubParsers(argparse._SubParsersAction):  # type: ignore[type-arg]
    """add_parser() that also passes ``help`` to the parser (its description if it has none)."""

    def add_parser(self, name: str, **kwargs: Any) -> argparse.ArgumentParser:
        parser = super().add_parser(name, **kwargs)
        if parser.description is None and kwargs.get("help"):
            parser.description = kwargs["help"]
        return parser


def usage_error(args: argparse.Namespace, message: str) -> NoReturn:
    """Exit 2 with ``message`` in the one-line form of a usage error."""
    prog = getattr(args, "_prog", "ringclimb")
    print(f"{prog}: {message} (see {prog} --help)", file=sys.stderr)
    raise SystemExit(2)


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
    g.add_argument("-i", "--interface", default=None,
                   help="python-can interface (socketcand, socketcan, ...)")
    g.add_argument("-c", "--channel", default=None,
                   help=f"channel (socketcand: the bus name, {DEFAULT_CHANNEL} on the hub)")
    g.add_argument("--host", default=None,
                   help=f"hub host (implies -i socketcand; {DEFAULT_HUB_HOST} when not given)")
    g.add_argument("--port", type=port_number, default=None,
                   help=f"hub port, 1-65535 (implies -i socketcand; {DEFAULT_HUB_PORT} when not "
                   "given)")
    g.add_argument("--bus-kwargs", nargs="+", type=_kv, default=[], metavar="KEY=VALUE",
                   help="more keyword arguments for can.Bus()")


def bus_from_args(args: argparse.Namespace) -> can.BusABC:
    return open_bus(args.interface, args.channel, host=args.host, port=args.port,
                    **dict(args.bus_kwargs))


def link_from_args(args: argparse.Namespace) -> CanLink:
    return CanLink(bus_from_args(args), retries=args.retries)


def _add_link_arguments(parser: argparse.ArgumentParser) -> None:
    add_bus_arguments(parser)
    parser.add_argument("--timeout", type=positive_float("timeout"), default=1.0,
                        help="seconds to wait for each answer")
    parser.add_argument("--retries", type=non_negative_int("retries"), default=1,
                        help="resends before giving up")


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _with_link(func: Callable[[CanLink, argparse.Namespace], int]) -> Callable[
        [argparse.Namespace], int]:
    def run(args: argparse.Namespace) -> int:
        try:
            link = link_from_args(args)
        except (can.CanError, OSError, ValueError, TimeoutError) as exc:
            print(f"ringclimb: cannot open the bus: {_one_line(exc)}", file=sys.stderr)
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
        print(f"ringclimb: cannot open the bus: {_one_line(exc)}", file=sys.stderr)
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
    p.add_argument("--count", type=positive_int("count"), default=None,
                   help="stop after N frames (default: run until Ctrl-C)")
    p.add_argument("--duration", type=positive_float("duration"), default=None,
                   help="stop after S seconds (default: run until Ctrl-C)")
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
    p = sub.add_parser("status", help="node state, role, clamp, faults (from heartbeats)",
                       description="Each node's state, role, clamp and active faults (by name), "
                       "from its heartbeats and status frames.")
    _add_link_arguments(p)
    p.add_argument("--node", type=int, choices=NODES, default=None,
                   help="the node to ask (default: both)")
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


def _param_names() -> str:
    return ", ".join(PARAM_IDS)


def _validate_param(args: argparse.Namespace) -> str | None:
    """The parameter exists and a new value is within its range (checked before sending)."""
    if args.param_cmd == "list":
        return None
    name = str(args.name)
    table = {p.name: p for p in param_table()}
    by_id = {p.id: p for p in param_table()}
    pdef = table.get(name)
    if pdef is None and name.isdigit():
        pdef = by_id.get(int(name))
    if pdef is None:
        close = difflib.get_close_matches(name, list(table), n=3)
        hint = f"did you mean {', '.join(close)}?" if close else f"known: {_param_names()}"
        return f"unknown parameter {name!r} ({hint})"
    if args.param_cmd == "set" and not pdef.min <= args.value <= pdef.max:
        unit = f" {pdef.unit}" if pdef.unit else ""
        return (f"{pdef.name} = {args.value} is out of range: {pdef.min}..{pdef.max}{unit}")
    return None


def register_param(sub: Subparsers) -> None:
    p = sub.add_parser("param", help="get, set or list node parameters over CAN",
                       description="Read or write a node's parameters over CAN (a write is "
                       "accepted only while the robot is idle with both rings clamped). "
                       f"Parameters: {_param_names()}.")
    psub = p.add_subparsers(dest="param_cmd", required=True, metavar="ACTION")
    for name, helptext in (("get", "read a parameter"), ("set", "write a parameter"),
                           ("list", "every parameter of a node")):
        q = psub.add_parser(name, help=helptext)
        _add_link_arguments(q)
        q.add_argument("--node", type=int, choices=NODES, default=1, help="the node to ask")
        if name != "list":
            q.add_argument("name", help="parameter name (or numeric id)")
        if name == "set":
            q.add_argument("value", type=int,
                           help="new value (an integer in the unit the name ends in; its range "
                           "is checked before sending)")
        q.set_defaults(func=_with_link(_param), validate=_validate_param)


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


def _validate_motion(args: argparse.Namespace) -> str | None:
    mm = getattr(args, "mm", None)
    if mm is not None and mm > CLIMB_MAX_MM:
        return f"distance must be 1..{CLIMB_MAX_MM} mm, not {mm}"
    return None


MOTION: tuple[tuple[Command, str, str, bool, int | None], ...] = (
    (Command.CLIMB, "climb MM millimetres",
     "Climb MM millimetres (the gait master, node 1, runs the climb; the command returns once "
     "the node has accepted it, `ringclimb status` follows it).", True, 1),
    (Command.DESCEND, "descend MM millimetres",
     "Descend MM millimetres (node 1 runs the gait).", True, 1),
    (Command.STOP, "stop moving",
     "Stop at the end of the current interval with both rings clamped (every node unless "
     "--node).", False, None),
    (Command.HOME, "return to the start",
     "Return to the start by replaying the stored clamped poses, without sensors (node 1).",
     False, 1),
    (Command.ESTOP, "emergency stop",
     "Emergency stop: the legs stop at once, the clamps close; every node unless --node. "
     "`ringclimb resume` leaves it.", False, None),
    (Command.RESUME, "leave STOPPED, ESTOP or a fault",
     "Leave STOPPED, ESTOP or a fault state and clear the faults (every node unless --node).",
     False, None),
)


def register_motion(sub: Subparsers) -> None:
    for cmd, helptext, description, takes_mm, default_node in MOTION:
        p = sub.add_parser(cmd.name.lower(), help=helptext, description=description)
        _add_link_arguments(p)
        if takes_mm:
            p.add_argument("mm", type=positive_int("distance"),
                           help=f"distance in mm, 1..{CLIMB_MAX_MM}")
        p.add_argument("--node", type=int, choices=NODES, default=default_node,
                       help="the node to send it to (default: "
                       f"{'every node' if default_node is None else default_node})")
        p.set_defaults(func=_with_link(_motion), command=cmd, validate=_validate_motion)


REGISTRARS: tuple[Registrar, ...] = (
    register_hub,
    register_monitor,
    register_status,
    register_param,
    register_motion,
)


def _extra_of(module: str) -> str | None:
    """The extra of this package that brings the top-level ``module`` (numpy → sim)."""
    try:
        requires = importlib.metadata.requires("ringclimb") or []
    except importlib.metadata.PackageNotFoundError:
        requires = []
    for req in requires:
        m = re.match(r"\s*([A-Za-z0-9_.\-]+).*;\s*extra\s*==\s*['\"]([^'\"]+)['\"]", req)
        if m and m.group(1).lower().replace("-", "_") == module.lower():
            return m.group(2)
    return "sim" if module in ("numpy", "matplotlib", "tqdm") else None


def needs_extra_registrar(commands: tuple[tuple[str, str], ...], extra: str,
                          missing: str) -> Registrar:
    """A registrar of commands that only say which extra to install (exit 2)."""
    def run(_args: argparse.Namespace) -> int:
        print(f"ringclimb {_args.subcommand} needs the [{extra}] extra ({missing} is not "
              f"installed): pip install 'ringclimb[{extra}]'", file=sys.stderr)
        return EXIT_USAGE

    def register(sub: Subparsers) -> None:
        for name, helptext in commands:
            p = sub.add_parser(name, help=f"{helptext} (needs the [{extra}] extra)",
                               add_help=False, prefix_chars="\0")
            p.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
            p.set_defaults(func=run)
    return register


def _optional_registrars(names: Iterable[str]) -> list[Registrar]:
    found: list[Registrar] = []
    for spec in names:
        module_name, func_name = spec.split(":", 1)
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue
            top = (exc.name or "").split(".")[0]
            extra = _extra_of(top)
            if top == "ringclimb" or extra is None or module_name not in EXTRA_COMMANDS:
                raise
            found.append(needs_extra_registrar(EXTRA_COMMANDS[module_name], extra, top))
            continue
        register = getattr(module, func_name, None)
        if callable(register):
            found.append(register)
    return found


def _subparsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in dict.fromkeys(action.choices.values()):
                out += [child, *_subparsers(child)]
    return out


def _finish(parser: argparse.ArgumentParser) -> None:
    """Every command: its example in the help, its prog for messages."""
    for p in [parser, *_subparsers(parser)]:
        example = EXAMPLES.get(p.prog)
        if example and not p.epilog:
            p.epilog = f"example:\n  {example}"
        p.set_defaults(_prog=p.prog)


def build_parser(registrars: Iterable[Registrar] | None = None) -> argparse.ArgumentParser:
    parser = CliParser(prog="ringclimb",
                       description="Drive and inspect the ringclimb robot (CAN, the nodes' "
                       "consoles), run the virtual bus, the firmware nodes and the simulator. "
                       "`ringclimb COMMAND --help` explains each command.")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more logging (-vv: debug)")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="subcommand", required=True, metavar="COMMAND")
    if registrars is None:
        registrars = [*REGISTRARS, *_optional_registrars(OPTIONAL_REGISTRARS)]
    for register in registrars:
        register(sub)
    _finish(parser)
    return parser


def parse(argv: Sequence[str] | None = None,
          parser: argparse.ArgumentParser | None = None) -> argparse.Namespace:
    """Parse and check the arguments (SystemExit 2 with a one-line message when they are bad,
    before anything is sent or started)."""
    parser = parser or build_parser()
    args = parser.parse_args(argv)
    validate: Callable[[argparse.Namespace], str | None] | None = getattr(args, "validate", None)
    problem = validate(args) if validate is not None else None
    if problem:
        usage_error(args, problem)
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse(argv)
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
