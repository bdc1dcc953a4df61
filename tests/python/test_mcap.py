"""reconf-decisions --mcap (docs/deployment.md, "Watching a run in
Foxglove"): the MCAP file of a recorded closed loop, read back with the
`mcap` library, holds the decisions of the CSV output, one topic per
channel of the log at the log's time stamps, JSON messages that follow their
schemas, the same JSON the live bridge makes (reconf.topics), and weighted
quartiles of every estimate; bad input is refused with one clear line.
Run by tools/test: tools/netns build/pyvenv/bin/python -m pytest -q tests/python
"""
import csv
import io
import json
import math
import struct
import subprocess

import numpy as np
import pytest
from mcap.reader import make_reader

from reconf import lcmtypes, topics
from lcm_recording import APPS, MISSION_ONLY, log_records, record

DECISIONS = str(APPS / "reconf-decisions")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("mcap")
    log = record(d)
    out = d / "run.mcap"
    proc = subprocess.run([DECISIONS, "--log", str(log), "--mcap", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return d, log, out


def read_mcap(path):
    """(summary, [(topic, schema, channel, message, decoded JSON)]) with
    every CRC checked."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        messages = [(c.topic, s, c, m, json.loads(m.data))
                    for s, c, m in reader.iter_messages(log_time_order=False)]
    return summary, messages


def csv_rows(log):
    proc = subprocess.run([DECISIONS, "--log", str(log)], capture_output=True, text=True,
                          check=True)
    return list(csv.DictReader(io.StringIO(proc.stdout)))


def numbers(text, kind):
    return [kind(x) for x in text.split()] if text else []


def test_the_decisions_are_the_csvs(run):
    _, log, out = run
    rows = csv_rows(log)
    decisions = [j for t, _, _, _, j in read_mcap(out)[1] if t == "/reconf/decision"]
    assert len(rows) >= 4 and len(decisions) == len(rows)
    for row, d in zip(rows, decisions):
        assert d["health_sequence"] == int(row["health_sequence"])
        assert d["mission_id"] == row["mission_id"]
        assert d["step"] == int(row["step"])
        assert d["system_fingerprint"] == row["system_fingerprint"]
        assert d["configuration"] == int(row["configuration"])
        assert d["configuration_name"] == row["configuration_name"]
        assert d["unit_on"] == numbers(row["unit_on"], int)
        assert d["unit_count"] == len(d["unit_on"])
        assert d["predicted_risk"] == float(row["predicted_risk"])  # 17 digits both
        assert d["plan_configuration"] == numbers(row["plan_configuration"], int)
        assert d["plan_risk"] == numbers(row["plan_risk"], float)
        assert d["plan_steps"] == len(d["plan_risk"])
        for key in ("iterations", "nodes", "status_code", "arena_bytes", "timestamp_us"):
            assert d[key] == int(row[key]), key
        assert d["status_text"] == row["status_text"]
        assert abs(d["decision_s"] - float(row["decision_s"])) <= 5e-7  # %.6f in the CSV
        # the alternatives, which the CSV does not carry: their visits add up
        assert d["alternative_count"] == len(d["alternative_visits"]) > 0
        assert sum(d["alternative_visits"]) == d["iterations"]


def test_every_reconf_channel_of_the_log_is_a_topic_at_the_log_times(run):
    _, log, out = run
    summary, messages = read_mcap(out)
    records = log_records(log)
    channels = {c for c, _, _ in records}
    assert channels == {topics.default_channel(n) for n in topics.NAMES}, \
        "the recording should hold every channel the daemon uses"
    assert {c.topic for c in summary.channels.values()} == \
        {"/reconf/" + c[len("RECONF_"):].lower() for c in channels}
    # message for record, in log order, at the record's time stamp (us -> ns)
    assert len(messages) == len(records) == summary.statistics.message_count
    for (channel, stamp_us, _), (topic, _, _, m, _) in zip(records, messages):
        assert topic == topics.topic(channel[len("RECONF_"):].lower())
        assert m.log_time == stamp_us * 1000 and m.publish_time == m.log_time
    counts = summary.statistics.channel_message_counts
    for c in summary.channels.values():
        assert counts[c.id] == sum(1 for t, *_ in messages if t == c.topic)
    assert summary.statistics.message_start_time == min(s for _, s, _ in records) * 1000
    assert summary.statistics.message_end_time == max(s for _, s, _ in records) * 1000


def conforms(value, schema, where):
    """The subset of JSON Schema the topics use: type (one or a list),
    properties with required ones and no others, items, pattern; and the
    topics' one convention, that a "number" is null where the double is not
    finite (their schemas say "number" alone: Foxglove and Lichtblick read
    one type a field and refuse a list such as ["number", "null"])."""
    kinds = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
    py = {"object": dict, "array": list, "string": str, "boolean": bool, "null": type(None)}
    ok = any((k == "integer" and isinstance(value, int) and not isinstance(value, bool))
             or (k == "number" and (value is None or isinstance(value, (int, float)))
                 and not isinstance(value, bool))
             or (k in py and isinstance(value, py[k])) for k in kinds)
    assert ok, f"{where}: {value!r} is not {kinds}"
    if isinstance(value, dict):
        assert set(schema["required"]) <= set(value) <= set(schema["properties"]), where
        for k, v in value.items():
            conforms(v, schema["properties"][k], f"{where}.{k}")
    if isinstance(value, list):
        for i, v in enumerate(value):
            conforms(v, schema["items"], f"{where}[{i}]")
    if "pattern" in schema:
        import re
        assert re.fullmatch(schema["pattern"], value), where


def test_messages_follow_the_schemas_of_python_reconf_topics(run):
    summary, messages = read_mcap(run[2])
    for name in topics.NAMES:  # one type a field: what Foxglove's schema reader takes
        assert '"type": [' not in topics.schema_text(name), name
    for s in summary.schemas.values():
        name = s.name[len("reconf."):]
        assert s.encoding == "jsonschema" and s.data.decode() == topics.schema_text(name)
    for topic, s, c, _, j in messages:
        assert c.message_encoding == "json" and topic == topics.topic(s.name[len("reconf."):])
        conforms(j, json.loads(s.data), topic)


def test_the_bridge_makes_the_same_json(run):
    """reconf.topics (the live bridge's converter) on the raw records gives
    the MCAP file's JSON, field for field."""
    _, log, out = run
    records = log_records(log)
    messages = read_mcap(out)[1]
    names = {topics.default_channel(n): n for n in topics.NAMES}
    for (channel, _, data), (_, _, _, _, j) in zip(records, messages):
        name = names[channel]
        msg = getattr(lcmtypes, topics.LCM_TYPES[name]).decode(data)
        assert topics.message_dict(name, msg) == j, channel


def interpolated(values, weights, q):
    """The documented rule by numpy, independently of the converter: the
    particles at p_i = (S_i - w_i/2 - w_0/2) / (1 - w_0/2 - w_last/2), a
    quantile interpolated between them."""
    order = np.lexsort((weights, values))
    x, w = np.asarray(values, float)[order], np.asarray(weights, float)[order]
    w = w / w.sum()
    p = (np.cumsum(w) - w / 2 - w[0] / 2) / (1 - w[0] / 2 - w[-1] / 2)
    return float(np.interp(q, p, x))


def test_the_quartiles_are_weighted_percentiles_of_the_particles(run):
    _, log, out = run
    health = [j for t, _, _, _, j in read_mcap(out)[1] if t == "/reconf/health"]
    raw = [lcmtypes.health_estimate_t.decode(d) for c, _, d in log_records(log)
           if c == "RECONF_HEALTH"]
    assert len(health) == len(raw) > 0
    spread = 0
    for h, msg in zip(health, raw):
        assert len(h["state_quartiles"]) == msg.state_dim > 0
        w = list(msg.weights) if msg.weight_count else [1.0] * msg.particle_count
        for row, values in zip(h["state_quartiles"], msg.states):
            for key, q in (("q25", 0.25), ("median", 0.5), ("q75", 0.75)):
                assert row[key] == pytest.approx(interpolated(values, w, q), rel=1e-12, abs=1e-300)
                if len(set(w)) == 1:  # equal weights: numpy's linear percentile
                    assert row[key] == pytest.approx(np.percentile(values, 100 * q), rel=1e-12)
            assert row["q25"] <= row["median"] <= row["q75"]
            spread += row["q75"] > row["q25"]
    assert spread > 0, "every estimate was a point: the check above proved little"


def test_weighted_quartiles_by_hand():
    # equal weights: p = 0, 1/3, 2/3, 1
    assert topics.weighted_quartiles([3.0, 1.0, 2.0, 4.0], [1, 1, 1, 1]) == \
        pytest.approx([1.75, 2.5, 3.25], rel=1e-15)
    # a heavy middle particle: p = 0, 0.5625, 1
    assert topics.weighted_quartiles([1.0, 2.0, 3.0], [0.3, 0.6, 0.1]) == \
        pytest.approx([1 + 0.25 / 0.5625, 1 + 0.5 / 0.5625, 2 + 0.1875 / 0.4375], rel=1e-12)
    assert topics.weighted_quartiles([5.0], [2.0]) == [5.0, 5.0, 5.0]
    assert topics.weighted_quartiles([1.0, math.nan], [1, 1]) == [None] * 3
    assert topics.weighted_quartiles([1.0, 2.0], [0.0, 0.0]) == [None] * 3
    assert topics.weighted_quartiles([1.0, 2.0], [1.0, -1.0]) == [None] * 3


def test_with_the_scenario_the_dimensions_are_named_with_their_wear_range(run):
    d, log, _ = run
    (d / "mission.ini").write_text(MISSION_ONLY)
    out = d / "named.mcap"
    proc = subprocess.run([DECISIONS, "--log", str(log), "--scenario", str(d / "mission.ini"),
                           "--mcap", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    messages = read_mcap(out)[1]
    units = set()
    for t, _, _, _, j in messages:
        if t == "/reconf/decision":
            units |= set(j["configuration_name"].replace("/", "+").split("+")) - {"none"}
    rows = [r for t, _, _, _, j in messages if t == "/reconf/health" for r in j["state_quartiles"]]
    assert rows
    labels = {r["dim"]: r["label"] for r in rows}
    assert len(set(labels.values())) == len(labels)  # one name a dimension
    assert {label.split(" ")[0] for label in labels.values()} <= units and units
    # the reference kinds measure wear in every state dimension: where a
    # unit starts and where it has failed, the particles from the one on
    for r in rows:
        assert r["new_value"] < r["failed_value"] and r["new_value"] <= r["q25"], r


# ---- bad input ----

def refused(args, status, pattern):
    proc = subprocess.run([DECISIONS] + args, capture_output=True, text=True)
    assert proc.returncode == status, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and pattern in lines[0], proc.stderr
    return lines[0]


def lcm_record(channel, data, stamp=1):
    return struct.pack(">IQQII", 0xEDA1DA01, 0, stamp, len(channel), len(data)) \
        + channel.encode() + data


def test_bad_input_is_refused_with_one_line(run, tmp_path):
    _, log, _ = run
    refused(["--log", str(log), "--mcap", str(tmp_path / "no" / "such" / "dir.mcap")], 2,
            "--mcap")
    refused(["--log", str(log), "--mcap", str(tmp_path)], 2, "Is a directory")
    refused(["--log", str(log), "--mcap", "/dev/full"], 1, "incomplete")
    refused(["--log", str(log), "--mcap", str(tmp_path / "a.mcap"), "--list"], 2, "exclude")
    refused(["--log", str(log), "--mcap", str(tmp_path / "a.mcap"), "--max-particles", "0"], 2,
            "--max-particles")
    text = tmp_path / "text.lcmlog"
    text.write_text("not an LCM log, just text that is long enough")
    refused(["--log", str(text), "--mcap", str(tmp_path / "a.mcap")], 2, "sync word")
    # a record on a reconf channel that is not its type, after a good one
    good = next(r for r in log_records(log) if r[0] == "RECONF_STATUS")
    bad = tmp_path / "bad.lcmlog"
    first = lcm_record(good[0], good[2])
    bad.write_bytes(first + lcm_record("RECONF_HEALTH", b"\x00" * 40))
    line = refused(["--log", str(bad), "--mcap", str(tmp_path / "a.mcap")], 2, "RECONF_HEALTH")
    assert f"at byte {len(first)}" in line
    # more particles than --max-particles
    est = next(r for r in log_records(log) if r[0] == "RECONF_HEALTH")
    many = tmp_path / "many.lcmlog"
    many.write_bytes(lcm_record(est[0], est[2]))
    n = lcmtypes.health_estimate_t.decode(est[2]).particle_count
    refused(["--log", str(many), "--mcap", str(tmp_path / "a.mcap"), "--max-particles",
             str(n - 1)], 2, "particle")
    # another channel is skipped and said so
    other = tmp_path / "other.lcmlog"
    other.write_bytes(lcm_record("SOMEONE_ELSE", b"x") + lcm_record(good[0], good[2]))
    proc = subprocess.run([DECISIONS, "--log", str(other), "--mcap", str(tmp_path / "o.mcap")],
                          capture_output=True, text=True)
    assert proc.returncode == 0 and "1 messages on 1 topics (1 records" in proc.stderr
    summary, messages = read_mcap(tmp_path / "o.mcap")
    assert [t for t, *_ in messages] == ["/reconf/status"]


def test_strings_are_escaped_and_ill_formed_utf8_replaced_as_python_does(tmp_path):
    """A status whose last_error holds quote, backslash, a control
    character, valid UTF-8 and ill-formed sequences: the JSON parses
    (strict UTF-8) and is what lcm-gen's Python decoder (errors="replace")
    makes of the same bytes."""
    marker = "Q" * 16
    msg = lcmtypes.status_t()
    msg.mission_id, msg.last_error = "m1", marker
    tricky = b"\xe0\x80A\xf0\x9f\x98\xed\xa0\x80\xc3\xff\"\\\x01\xc3\xa9"
    assert len(tricky) == len(marker)
    data = msg.encode().replace(marker.encode(), tricky)
    log = tmp_path / "tricky.lcmlog"
    log.write_bytes(lcm_record("RECONF_STATUS", data))
    out = tmp_path / "tricky.mcap"
    subprocess.run([DECISIONS, "--log", str(log), "--mcap", str(out)], check=True,
                   capture_output=True)
    (_, _, _, _, j), = read_mcap(out)[1]
    want = tricky.decode("utf-8", "replace")
    assert j["last_error"] == want and want.count("\ufffd") == 8
    assert j == topics.message_dict("status", lcmtypes.status_t.decode(data))
