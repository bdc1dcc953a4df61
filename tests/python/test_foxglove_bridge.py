"""The live Foxglove bridge (python -m reconf.foxglove_bridge,
docs/deployment.md, "Watching a run in Foxglove"): it publishes the topics,
schemas and JSON that reconf-decisions --mcap writes for the same messages,
drops what is too large or does not decode, refuses bad flags, listens on
127.0.0.1 by default, and a WebSocket client of the Foxglove protocol sees
the channels advertised and receives a decision sent over LCM.
Run by tools/test: tools/netns build/pyvenv/bin/python -m pytest -q tests/python
"""
import json
import os
import pathlib
import select
import signal
import struct
import subprocess
import sys

import pytest
from mcap.reader import make_reader

from reconf import foxglove_bridge, lcmtypes, topics
import reconf
from lcm_recording import APPS, MISSION_ONLY, URL, in_netns, log_records, record

BRIDGE = [sys.executable, "-m", "reconf.foxglove_bridge"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("bridge")
    log = record(d)
    out = d / "run.mcap"
    subprocess.run([str(APPS / "reconf-decisions"), "--log", str(log), "--mcap", str(out)],
                   check=True, capture_output=True)
    with open(out, "rb") as f:
        mcap = [(c.topic, json.loads(m.data))
                for _, c, m in make_reader(f).iter_messages(log_time_order=False)]
    return log, mcap


def test_the_bridge_publishes_what_the_mcap_file_holds(run):
    log, mcap = run
    published = []
    bridge = foxglove_bridge.Bridge(lambda name, payload: published.append((name, payload)),
                                    "RECONF_DECISION")
    for channel, _, data in log_records(log):
        bridge.handle(channel, data)
    bridge.handle("SOMEONE_ELSE", b"ignored")
    assert bridge.dropped == 0 and bridge.published == len(mcap)
    assert [(topics.topic(n), json.loads(p)) for n, p in published] == mcap
    assert {n for n, _ in published} == set(topics.NAMES)


def test_with_a_scenario_the_bridge_labels_as_reconf_decisions_does(run, tmp_path):
    log, _ = run
    scenario = tmp_path / "mission.ini"
    scenario.write_text(MISSION_ONLY)
    out = tmp_path / "named.mcap"
    subprocess.run([str(APPS / "reconf-decisions"), "--log", str(log), "--scenario", str(scenario),
                    "--mcap", str(out)], check=True, capture_output=True)
    with open(out, "rb") as f:
        mcap = [(c.topic, json.loads(m.data))
                for _, c, m in make_reader(f).iter_messages(log_time_order=False)]
    published = []
    bridge = foxglove_bridge.Bridge(lambda name, payload: published.append((name, payload)),
                                    "RECONF_DECISION",
                                    names=topics.system_names(reconf.load(str(scenario))))
    for channel, _, data in log_records(log):
        bridge.handle(channel, data)
    assert [(topics.topic(n), json.loads(p)) for n, p in published] == mcap
    health = [j for t, j in mcap if t == "/reconf/health"]
    assert health and all("label" in r and "failed_value" in r
                          for j in health for r in j["state_quartiles"])


def test_the_bridge_drops_what_it_cannot_read(run, capsys):
    log, _ = run
    records = log_records(log)
    published = []
    est = next(d for c, _, d in records if c == "RECONF_HEALTH")
    n = lcmtypes.health_estimate_t.decode(est).particle_count
    bridge = foxglove_bridge.Bridge(lambda *m: published.append(m), "MY_DECISIONS",
                                    max_particles=n - 1, max_bytes=len(est))
    bridge.handle("RECONF_HEALTH", est)                       # too many particles
    bridge.handle("RECONF_STATUS", b"\x00" * 16)              # not a status
    bridge.handle("RECONF_MISSION", b"\x00" * (len(est) + 1))  # too long
    decision = next(d for c, _, d in records if c == "RECONF_DECISION")
    bridge.handle("RECONF_DECISION", decision)                 # not the decision channel now
    bridge.handle("MY_DECISIONS", decision + b"\0")            # walked within bounds first
    bridge.handle("MY_DECISIONS", decision)
    assert bridge.dropped == 4 and [m[0] for m in published] == ["decision"]
    err = capsys.readouterr().err
    assert "particle_count" in err and "does not decode as status_t" in err
    assert "trailing bytes" in err
    assert "--max-bytes" in err


@pytest.mark.parametrize("flags, pattern", [
    (["--port", "70000"], "--port"),
    (["--port", "x"], "--port"),
    (["--host", "example.com"], "--host"),
    (["--max-particles", "0"], "--max-particles"),
    (["--max-bytes", "-1"], "--max-bytes"),
    (["--decision-channel", ""], "--decision-channel"),
    (["--verbose"], "unrecognized"),
    (["--lcm-url", "bogus://x"], "--lcm-url"),
    (["--scenario", "/no/such/file.ini"], "--scenario"),
])
def test_bad_flags_are_refused(flags, pattern):
    proc = subprocess.run(BRIDGE + flags, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert pattern in proc.stderr.strip().splitlines()[-1], proc.stderr


def listening_on(port):
    """The local addresses of the TCP sockets listening on `port`."""
    found = []
    for line in pathlib.Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        addr, p = local.split(":")
        if int(p, 16) == port and state == "0A":  # TCP_LISTEN
            found.append(".".join(str(b) for b in reversed(bytes.fromhex(addr))))
    return found


def test_live_bridge_over_websocket(run):
    if os.environ.get("RECONF_IN_NETNS") != "1":
        # udpm:// needs the private namespace: this test, again, inside one
        proc = subprocess.run(in_netns([sys.executable, "-m", "pytest", "-q", "-p",
                                        "no:cacheprovider",
                                        f"{__file__}::test_live_bridge_over_websocket"]),
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        return
    live(run)


def live(run):
    import lcm
    from websockets.sync.client import connect
    log, mcap = run
    bridge = subprocess.Popen(BRIDGE + ["--lcm-url", URL, "--port", "0"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    try:
        ready, _, _ = select.select([bridge.stdout], [], [], 60)
        assert ready, "the bridge said nothing in 60 s"
        line = bridge.stdout.readline()
        assert line.startswith("foxglove_bridge: ws://127.0.0.1:"), line
        port = int(line.split("ws://127.0.0.1:")[1].split()[0])
        assert listening_on(port) == ["127.0.0.1"]
        taken = subprocess.run(BRIDGE + ["--lcm-url", URL, "--port", str(port)],
                               capture_output=True, text=True, timeout=60)
        assert taken.returncode == 2 and f"cannot listen on 127.0.0.1:{port}" in taken.stderr
        # foxglove-sdk 0.30 speaks foxglove.sdk.v1; earlier releases foxglove.websocket.v1
        with connect(f"ws://127.0.0.1:{port}", open_timeout=30,
                     subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"]) as ws:
            assert json.loads(ws.recv(timeout=30))["op"] == "serverInfo"
            advertise = json.loads(ws.recv(timeout=30))
            assert advertise["op"] == "advertise"
            channels = {c["topic"]: c for c in advertise["channels"]}
            assert set(channels) == {topics.topic(n) for n in topics.NAMES}
            for n in topics.NAMES:
                c = channels[topics.topic(n)]
                assert (c["encoding"], c["schemaEncoding"]) == ("json", "jsonschema")
                assert c["schemaName"] == "reconf." + n and c["schema"] == topics.schema_text(n)
            decision_id = channels["/reconf/decision"]["id"]
            ws.send(json.dumps({"op": "subscribe",
                                "subscriptions": [{"id": 7, "channelId": decision_id}]}))
            raw = next(d for c, _, d in log_records(log) if c == "RECONF_DECISION")
            want = next(j for t, j in mcap if t == "/reconf/decision")
            bus = lcm.LCM(URL)
            got = None
            for _ in range(100):  # until the subscription has reached the server
                bus.publish("RECONF_DECISION", raw)
                try:
                    frame = ws.recv(timeout=0.3)
                except TimeoutError:
                    continue
                if isinstance(frame, bytes):
                    got = frame
                    break
            assert got is not None, "no message on /reconf/decision"
            opcode, sub, log_time = struct.unpack_from("<BIQ", got)
            assert (opcode, sub) == (1, 7) and log_time > 0
            assert json.loads(got[13:]) == want
        bridge.send_signal(signal.SIGTERM)
        out, err = bridge.communicate(timeout=60)
        assert bridge.returncode == 0, err
        assert "published" in err and " 0 dropped" in err, err
    finally:
        if bridge.poll() is None:
            bridge.kill()
            bridge.wait()
