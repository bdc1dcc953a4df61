"""A live bridge from the LCM bus to Foxglove (docs/deployment.md, "Watching
a run in Foxglove"):

    python -m reconf.foxglove_bridge [--lcm-url URL] [--host 127.0.0.1] [--port 8765]

subscribes to the reconf channels and publishes each message on a Foxglove
WebSocket server (the foxglove-sdk package) under the topics and JSON
Schemas reconf-decisions --mcap writes (reconf.topics), so that a layout
made for a recording works live. Foxglove's "Open connection" ->
ws://127.0.0.1:8765 shows it. The server listens on 127.0.0.1 unless --host
says otherwise: it has no authentication.

Input is bounded: a message longer than --max-bytes, one that does not
decode as its type, or an estimate of more than --max-particles particles
is dropped and counted (the first few are named on stderr). A message's
log time is its arrival (the bus carries no log time).
"""
from __future__ import annotations

import argparse
import ipaddress
import re
import select
import signal
import sys
import time
from typing import Callable, Dict, List, Optional

from . import topics
from .view import bounded

MAX_BYTES = 64 << 20     # as reconf-decisions' largest record
MAX_PARTICLES = 100000   # RC_MAX_PARTICLES
NAMED_DROPS = 10         # drops named on stderr; the rest are only counted


def _port(text: str) -> int:
    try:
        port = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{port} not in 0..65535 (0: any free port)")
    return port


def _host(text: str) -> str:
    try:
        return str(ipaddress.ip_address(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an IP address: {text!r}") from None


def _bounded(name: str, lo: int, hi: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            v = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{v} not in {lo}..{hi}")
        return v
    parse.__name__ = name
    return parse


def _channel(text: str) -> str:
    if not 1 <= len(text.encode("utf-8")) <= 255 or any(c in text for c in "\0\r\n"):
        raise argparse.ArgumentTypeError("a channel name is 1..255 bytes on one line")
    return text


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m reconf.foxglove_bridge",
                                description="Publish the reconf LCM channels on a Foxglove "
                                            "WebSocket server (docs/deployment.md).")
    p.add_argument("--lcm-url", default="", metavar="URL",
                   help="the LCM provider (default: LCM's, udpm://239.255.76.67:7667?ttl=0)")
    p.add_argument("--host", type=_host, default="127.0.0.1",
                   help="the address the server listens on (default 127.0.0.1)")
    p.add_argument("--port", type=_port, default=8765,
                   help="its port, 0..65535, 0 any free one (default 8765)")
    p.add_argument("--decision-channel", type=_channel, default=topics.default_channel("decision"),
                   metavar="NAME", help="the decision channel (default RECONF_DECISION)")
    p.add_argument("--max-particles", type=_bounded("particles", 1, MAX_PARTICLES),
                   default=MAX_PARTICLES, metavar="N",
                   help=f"most particles of an estimate, 1..{MAX_PARTICLES}")
    p.add_argument("--max-bytes", type=_bounded("bytes", 1, MAX_BYTES), default=MAX_BYTES,
                   metavar="N", help=f"longest message, 1..{MAX_BYTES}")
    p.add_argument("--scenario", metavar="FILE",
                   help="label the estimates' dimensions with this system's units and wear "
                        "ranges when their fingerprint is its own (as reconf-decisions)")
    return p.parse_args(argv)


class Bridge:
    """Decode, convert and publish: `publish(name, json_bytes)` is called for
    every message that passed, `drop(channel, why)` for every other."""

    def __init__(self, publish: Callable[[str, bytes], None], decision_channel: str,
                 max_particles: int = MAX_PARTICLES, max_bytes: int = MAX_BYTES,
                 names: Optional[Dict[str, object]] = None):
        self.publish = publish
        self.names = names  # topics.system_names of --scenario, or None
        self.max_particles = max_particles
        self.max_bytes = max_bytes
        self.schemas = {n: topics.schema(n) for n in topics.NAMES}
        self.channels: Dict[str, str] = {topics.default_channel(n): n for n in topics.NAMES
                                         if n != "decision"}
        self.channels[decision_channel] = "decision"
        self.dropped = 0
        self.published = 0

    def drop(self, channel: str, why: str) -> None:
        self.dropped += 1
        if self.dropped <= NAMED_DROPS:
            more = " (further drops are only counted)" if self.dropped == NAMED_DROPS else ""
            print(f"foxglove_bridge: dropped a message on {channel}: {why}{more}",
                  file=sys.stderr, flush=True)

    def handle(self, channel: str, data: bytes) -> None:
        name = self.channels.get(channel)
        if name is None:
            return
        if len(data) > self.max_bytes:
            self.drop(channel, f"{len(data)} bytes, above --max-bytes {self.max_bytes}")
            return
        try:  # walked within its bounds first: lcm-gen's decoder trusts the counts
            msg = bounded.decode(topics.LCM_TYPES[name], data)
        except Exception as e:  # bounded.Rejected, or the decoder's ValueError, struct.error
            self.drop(channel, f"does not decode as {topics.LCM_TYPES[name]}: {e}")
            return
        if name == "health":
            why = self.health_check(msg)
            if why:
                self.drop(channel, why)
                return
        try:
            payload = topics.message_json(name, msg, self.schemas, self.names)
        except (TypeError, ValueError, AttributeError) as e:
            self.drop(channel, f"cannot be written as JSON: {e}")
            return
        self.publish(name, payload)
        self.published += 1

    def health_check(self, msg) -> Optional[str]:
        if not 1 <= msg.particle_count <= self.max_particles:
            return f"particle_count {msg.particle_count} not in 1..{self.max_particles}"
        if msg.weight_count not in (0, msg.particle_count):
            return f"weight_count {msg.weight_count}: 0 or particle_count"
        if msg.state_dim < 0:
            return f"state_dim {msg.state_dim}"
        return None


def foxglove_channels(context=None) -> Dict[str, object]:
    """One foxglove.Channel per topic, with its JSON Schema."""
    import foxglove
    return {n: foxglove.Channel(topics.topic(n), message_encoding="json", context=context,
                                schema=foxglove.Schema(name="reconf." + n, encoding="jsonschema",
                                                       data=topics.schema_text(n).encode()))
            for n in topics.NAMES}


def main(argv: Optional[List[str]] = None) -> int:
    args = parse_args(argv)
    names = None
    if args.scenario is not None:
        from . import load, Error
        try:
            names = topics.system_names(load(args.scenario))
        except (Error, OSError) as e:
            print(f"foxglove_bridge: --scenario: {e}", file=sys.stderr)
            return 2
    import foxglove
    import lcm
    try:
        bus = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    except Exception as e:
        print(f"foxglove_bridge: --lcm-url {args.lcm_url!r}: {e}", file=sys.stderr)
        return 2
    try:
        server = foxglove.start_server(name="reconf", host=args.host, port=args.port)
    except Exception as e:
        print(f"foxglove_bridge: cannot listen on {args.host}:{args.port}: {e}", file=sys.stderr)
        return 2
    channels = foxglove_channels()
    bridge = Bridge(lambda name, payload: channels[name].log(payload, log_time=time.time_ns()),
                    args.decision_channel, args.max_particles, args.max_bytes, names)
    for channel in bridge.channels:
        bus.subscribe(_exact(channel), bridge.handle)
    stop = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.append(1))
    print(f"foxglove_bridge: ws://{args.host}:{server.port} (topics "
          + ", ".join(topics.topic(n) for n in topics.NAMES) + ")", flush=True)
    try:
        # select, not lcm's handle_timeout: a signal interrupting the wait
        # runs its handler and the wait goes on (PEP 475) instead of failing
        while not stop:
            readable, _, _ = select.select([bus.fileno()], [], [], 0.1)
            if readable:
                bus.handle()
    finally:
        server.stop()
    print(f"foxglove_bridge: stopping: {bridge.published} published, {bridge.dropped} dropped",
          file=sys.stderr)
    return 0


def _exact(channel: str) -> str:
    """LCM subscribes by regular expression (anchored at both ends): this one
    matches `channel` only."""
    return re.escape(channel)


if __name__ == "__main__":
    sys.exit(main())
