"""A recorded closed loop for the Foxglove tests (test_mcap.py,
test_foxglove_bridge.py): lcm-logger records reconfd (with advice on, so
that every channel the daemon uses is in the log) and reconf-sim --policy
daemon over udpm:// in a private network namespace (tools/netns), as
tests/cli/lcm_replay.sh does."""
import os
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]
APPS = pathlib.Path(os.environ.get("RECONF_APPS", ROOT / "build" / "apps"))
URL = "udpm://239.255.76.67:7667?ttl=0"
# the reference system and mission; --deadline-ms 0: no wall-clock cut
SETTINGS = "--particles 40 --iterations 300 --deadline-ms 0 --seed 3"
# the reference system with its mission given in a file, for --scenario
MISSION_ONLY = "[mission]\nspeeds_mps = 4.4, 5.35, 4.2, 5.55\n"

RECORD = f"""set -euo pipefail
lcm-logger -q -f --lcm-url='{URL}' -c 'RECONF_.*' run.lcmlog >logger.err 2>&1 &
logger=$!
"{APPS}/reconfd" {SETTINGS} --min-success 0.99 >daemon.out 2>daemon.err &
daemon=$!
# the daemon's first heartbeat in the log: logger and daemon are both up
for _ in $(seq 3000); do grep -aqF RECONF_STATUS run.lcmlog 2>/dev/null && break; sleep 0.1; done
status=0
"{APPS}/reconf-sim" --policy daemon {SETTINGS} --daemon-timeout-ms 20000 --csv sim.csv \
  >sim.out 2>sim.err || status=$?
decisions=$(grep -v '^#' sim.csv | tail -n +2 | wc -l)
# until the last decision reaches the logger (a safety net of 5 minutes)
for _ in $(seq 3000); do
  [ "$("{APPS}/reconf-decisions" --log run.lcmlog 2>/dev/null | tail -n +2 | wc -l)" -ge \
    "$decisions" ] && break
  sleep 0.1
done
kill -TERM $daemon
wait $daemon || status=$?
kill -INT $logger
wait $logger || true
exit $status
"""


def in_netns(argv):
    """argv inside a private network namespace (tools/netns), or as it is
    when already inside one (tools/test runs pytest so)."""
    if os.environ.get("RECONF_IN_NETNS") == "1":
        return list(argv)
    return [str(ROOT / "tools" / "netns")] + list(argv)


def record(directory: pathlib.Path) -> pathlib.Path:
    """Record the loop into directory/run.lcmlog and return its path."""
    (directory / "record.sh").write_text(RECORD)
    proc = subprocess.run(in_netns(["bash", "record.sh"]), cwd=directory,
                          capture_output=True, text=True, timeout=600)
    errs = " ".join((directory / f).read_text() for f in ("sim.err", "daemon.err", "logger.err")
                    if (directory / f).exists())
    assert proc.returncode == 0, f"the recorded loop failed: {proc.stderr} {errs}"
    return directory / "run.lcmlog"


def log_records(path: pathlib.Path):
    """Every record of an LCM log as (channel, timestamp_us, data), read by
    LCM's own Python reader (not reconf-decisions')."""
    import lcm
    log = lcm.EventLog(str(path), "r")
    try:
        return [(e.channel, e.timestamp, e.data) for e in log]
    finally:
        log.close()
