"""python -m reconf.view [--lcm-url URL] [--port PORT | --listen-fd FD] [--scenario FILE]:
the live page of a running reconfd on http://127.0.0.1:PORT/ (docs/deployment.md,
"The live page"). Exit 2 on a bad flag, naming it; 1 when LCM or the port
cannot be opened."""
from __future__ import annotations

import argparse
import re
import signal
import socket
import sys
import threading
from typing import Any, Dict, List, Optional

from .server import make_server
from .state import CHANNEL_TYPES, ViewState

DEFAULT_PORT = 8765
MAX_URL = 512
# LCM's providers (lcm_create): multicast UDP, in-process queue, log file, TCP.
URL_RE = re.compile(r"(udpm|memq|file|tcpq)://[!-~]*")


def _port(text: str) -> int:
    if not re.fullmatch(r"[0-9]{1,5}", text) or not 1 <= int(text) <= 65535:
        raise argparse.ArgumentTypeError(f"'{text}' is not a port from 1 to 65535")
    return int(text)


def _url(text: str) -> str:
    if len(text) > MAX_URL or not URL_RE.fullmatch(text):
        raise argparse.ArgumentTypeError(
            f"'{text[:80]}' is not an LCM URL (udpm://, memq://, file:// or tcpq://, "
            f"printable ASCII, at most {MAX_URL} characters)")
    return text


def _fd(text: str) -> int:
    if not re.fullmatch(r"[0-9]{1,4}", text) or not 3 <= int(text) <= 1023:
        raise argparse.ArgumentTypeError(f"'{text}' is not a file descriptor from 3 to 1023")
    return int(text)


def listening_socket(fd: int) -> socket.socket:
    """The inherited socket `fd`, checked: TCP, listening, on 127.0.0.1."""
    try:
        sock = socket.socket(fileno=fd)
    except OSError as err:
        raise ValueError(f"{fd} is not a socket ({err.strerror})") from None
    try:
        listening = sock.getsockopt(socket.SOL_SOCKET, socket.SO_ACCEPTCONN)
        ok = (sock.family == socket.AF_INET and sock.type == socket.SOCK_STREAM and
              listening and sock.getsockname()[0] == "127.0.0.1")
    except OSError:
        ok = False
    if not ok:
        sock.detach()
        raise ValueError(f"{fd} is not a TCP socket listening on 127.0.0.1")
    return sock


def parse(argv: Optional[List[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="python -m reconf.view", allow_abbrev=False,
        description="The live page of a running reconfd: the mission's timeline, each unit's "
                    "degradation, the decision's alternatives and the daemon's health, on "
                    "http://127.0.0.1:PORT/ (docs/deployment.md, \"The live page\").")
    p.add_argument("--lcm-url", type=_url, default="udpm://239.255.76.67:7667?ttl=0",
                   help="LCM URL of reconfd's channels [udpm://239.255.76.67:7667?ttl=0, "
                        "LCM's default]")
    p.add_argument("--port", type=_port, default=None,
                   help=f"port on 127.0.0.1 [{DEFAULT_PORT}]")
    p.add_argument("--listen-fd", type=_fd, metavar="FD",
                   help="serve on this inherited socket, listening on 127.0.0.1, instead "
                        "of opening --port (tools/run --daemon --view: the page answers "
                        "outside the loop's network namespace)")
    p.add_argument("--scenario", metavar="FILE",
                   help="the scenario reconfd plans for: names of units, configurations and "
                        "failure levels [the built-in reference]")
    args = p.parse_args(argv)
    args.port_given = args.port is not None
    if not args.port_given:
        args.port = DEFAULT_PORT
    if args.listen_fd is not None and args.port_given:
        p.error("--listen-fd and --port exclude each other")
    return args


def names_of(path: Optional[str]) -> Dict[str, Any]:
    """What the page names from the scenario (reconf.Scenario)."""
    import reconf
    sc = reconf.load(path) if path else reconf.Scenario()
    return {"fingerprint": sc.fingerprint, "units": list(sc.units),
            "groups": [[g, k, list(u)] for g, k, u in sc.groups],
            "state_labels": list(sc.state_labels),
            "wear_ranges": [None if r is None else list(r) for r in sc.wear_ranges],
            "configurations": list(sc.configurations)}


def _listen(lc, state: ViewState, stop: threading.Event) -> None:
    while not stop.is_set():
        lc.handle_timeout(200)


def main(argv: Optional[List[str]] = None) -> int:
    args = parse(argv)
    import reconf
    try:
        names = names_of(args.scenario)
    except (reconf.InputError, OSError) as err:
        print(f"reconf.view: --scenario: {err}", file=sys.stderr)
        return 2
    try:
        import lcm
    except ImportError:
        print("reconf.view: the lcm module is missing (pip install reconf[lcm])", file=sys.stderr)
        return 1
    state = ViewState(names)
    try:
        lc = lcm.LCM(args.lcm_url)
        for channel in CHANNEL_TYPES:
            lc.subscribe(channel, state.receive)
    except (RuntimeError, OSError) as err:
        print(f"reconf.view: --lcm-url {args.lcm_url}: {err}", file=sys.stderr)
        return 1
    try:
        sock = None if args.listen_fd is None else listening_socket(args.listen_fd)
    except ValueError as err:
        print(f"reconf.view: --listen-fd: {err}", file=sys.stderr)
        return 2
    try:
        server = make_server(state, args.port, sock)
    except OSError as err:
        print(f"reconf.view: --port {args.port}: {err}", file=sys.stderr)
        return 1
    port = server.socket.getsockname()[1]
    stop = threading.Event()
    listener = threading.Thread(target=_listen, args=(lc, state, stop), daemon=True)
    listener.start()
    signal.signal(signal.SIGTERM, lambda *_: threading.Thread(target=server.shutdown).start())
    print(f"reconf.view: http://127.0.0.1:{port}/ (LCM {args.lcm_url})", flush=True)
    try:
        server.serve_forever(poll_interval=0.2)
    except KeyboardInterrupt:
        pass
    finally:
        stop.set()
        server.server_close()
        listener.join(timeout=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
