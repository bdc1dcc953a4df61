#!/usr/bin/env bash
# Record and replay (docs/deployment.md, "Recording and replaying"): a closed
# loop (reconfd and reconf-sim --policy daemon over udpm:// in a private
# network namespace, a 6-step mission with a mission update) is recorded
# with lcm-logger; its missions and estimates are replayed with
# lcm-logplayer, in a second namespace, into a fresh reconfd with the same
# settings; the fresh daemon's decisions, decoded by reconf-decisions, are
# those of the recorded run, health sequence for health sequence.
# "The same": every column of reconf-decisions but decision_s and
# timestamp_us (wall-clock figures), i.e. mission, step, sequence,
# fingerprint, configuration, its name and units, predicted risk (17
# digits), the whole plan with its risks, iterations, nodes, status and
# arena. Also checks reconf-decisions' refusal of bad logs.
#
# usage: bash lcm_replay.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
apps="$(dirname "$sim")"
for tool in reconfd reconf-decisions; do
  [ -x "$apps/$tool" ] || fail "no executable $tool next to reconf-sim"
done
for tool in lcm-logger lcm-logplayer; do
  command -v "$tool" >/dev/null || fail "$tool not found (liblcm-bin, tools/setup)"
done

url='udpm://239.255.76.67:7667?ttl=0'
cat >short.ini <<'EOF'
; six steps, the last two at high demand
[mission]
speeds_mps = 4.4, 5.35, 4.2, 5.55, 6.0, 6.1
EOF
# --deadline-ms 0: the replay's decisions are compared with the recording's,
# and the default deadline binds on a slow or busy machine (docs/deployment.md).
settings=(--scenario short.ini --particles 40 --iterations 800 --deadline-ms 0 --seed 5)

# wait_for FILE PATTERN WHAT: a fixed string in a binary log, waited for up
# to 5 minutes (a safety net; it comes within a second).
cat >wait_for.bash <<'EOS'
wait_for() {
  for _ in $(seq 3000); do
    grep -aqF "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "timed out waiting for $3" >&2
  return 1
}
EOS

echo "check: a recorded closed loop"
cat >record.sh <<EOS
set -euo pipefail
source wait_for.bash
lcm-logger -q -f --lcm-url='$url' -c 'RECONF_.*' run.lcmlog >logger.err 2>&1 &
logger=\$!
"$apps/reconfd" ${settings[*]} >daemon.out 2>daemon.err &
daemon=\$!
# the daemon's first heartbeat in the log: logger and daemon are both up
wait_for run.lcmlog RECONF_STATUS "the first heartbeat in the log"
status=0
"$sim" --policy daemon ${settings[*]} --mission-update 5:6.1,4.2 --daemon-timeout-ms 20000 \
  --csv sim.csv >sim.out 2>sim.err || status=\$?
# until the last decision reaches the logger (a safety net of 5 minutes)
for _ in \$(seq 3000); do
  [ "\$("$apps/reconf-decisions" --log run.lcmlog 2>/dev/null | wc -l)" -ge 7 ] && break
  sleep 0.1
done
kill -TERM \$daemon
wait \$daemon || status=\$?
kill -INT \$logger
wait \$logger || true
exit \$status
EOS
"$src/tools/netns" bash record.sh || fail "the recorded loop failed: $(cat sim.err daemon.err logger.err 2>/dev/null)"
! grep -q warning sim.err || fail "the simulator warned: $(cat sim.err)"
grep -qF "(0 fallbacks)" daemon.err || fail "the daemon fell back: $(cat daemon.err)"

"$apps/reconf-decisions" --log run.lcmlog --scenario short.ini >run.csv 2>run.err \
  || fail "reconf-decisions on the recorded log: $(cat run.err)"
[ "$(wc -l <run.csv)" -eq 7 ] || fail "expected 6 recorded decisions: $(cat run.csv)"
echo "check: the recorded decisions are the ones the simulator applied"
cut -d, -f6 run.csv | tail -n +2 >run.names
grep -v "^#" sim.csv | cut -d, -f4 | tail -n +2 >sim.names
cmp -s run.names sim.names || fail "log and simulator differ: $(diff run.names sim.names)"

echo "check: the log replayed into a fresh reconfd"
# The estimates keep their recorded time stamps, so the fresh daemon takes
# them at any age (--max-age-ms 0); only the inputs are played, and the
# replay log records them with the fresh daemon's decisions.
cat >replay.sh <<EOS
set -euo pipefail
source wait_for.bash
speed=\$1
lcm-logger -q -f --lcm-url='$url' -c 'RECONF_.*' replay.lcmlog >logger2.err 2>&1 &
logger=\$!
"$apps/reconfd" ${settings[*]} --max-age-ms 0 >daemon2.out 2>daemon2.err &
daemon=\$!
wait_for replay.lcmlog RECONF_STATUS "the fresh daemon's first heartbeat"
status=0
lcm-logplayer --lcm-url='$url' -s "\$speed" -e '^RECONF_(MISSION|HEALTH)\$' run.lcmlog \
  >player.err 2>&1 || status=\$?
# until the fresh daemon has answered the last recorded sequence (a safety
# net of 5 minutes)
last=\$(tail -n 1 run.csv | cut -d, -f1)
for _ in \$(seq 3000); do
  "$apps/reconf-decisions" --log replay.lcmlog 2>/dev/null | cut -d, -f1 | grep -qx "\$last" && break
  sleep 0.1
done
kill -TERM \$daemon
wait \$daemon || status=\$?
kill -INT \$logger
wait \$logger || true
exit \$status
EOS
# inputs_order LOG: the channels of missions, estimates and decisions in order
inputs_order() {
  "$apps/reconf-decisions" --log "$1" --list | cut -d, -f3 | grep -E '^RECONF_(MISSION|HEALTH|DECISION)$'
}
inputs_order run.lcmlog >run.order
# The daemon answers what it has when it dequeues it: an estimate still
# queued when the next input arrives (a mission update, or a newer estimate
# that supersedes it) is planned differently. That happens when the fresh
# daemon plans slower than the recorded one (a loaded machine), and shows in
# the replay log as another order of inputs and decisions; then the replay
# is run again at half the speed, down to 1/32. It starts at half speed:
# the simulator sends the next estimate within a millisecond of a decision,
# and a fresh process's first plan is slower than the recorded one's.
replayed=""
for speed in 0.5 0.25 0.125 0.0625 0.03125; do
  "$src/tools/netns" bash replay.sh "$speed" \
    || fail "the replay failed: $(cat player.err daemon2.err logger2.err 2>/dev/null)"
  inputs_order replay.lcmlog >replay.order
  if cmp -s run.order replay.order; then
    replayed=$speed
    break
  fi
  echo "note: at speed $speed the inputs reached the fresh daemon out of the recorded order"
done
[ -n "$replayed" ] || fail "no replay kept the recorded order: $(diff run.order replay.order)"
echo "check: replayed at speed $replayed in the recorded order"
grep -qF "(0 fallbacks)" daemon2.err || fail "the fresh daemon fell back: $(cat daemon2.err)"
grep -qF " 0 superseded" daemon2.err || fail "the fresh daemon superseded estimates: $(cat daemon2.err)"
"$apps/reconf-decisions" --log replay.lcmlog --scenario short.ini >replay.csv 2>replay.err \
  || fail "reconf-decisions on the replay log: $(cat replay.err)"

echo "check: the same decisions, health sequence for health sequence"
cut -d, -f1-15 run.csv >run.cols
cut -d, -f1-15 replay.csv >replay.cols
cmp -s run.cols replay.cols || fail "decisions differ: $(diff run.cols replay.cols); fresh daemon: $(cat daemon2.err)"
grep -q "mission update: from step 5" sim.out || fail "no mission update in: $(cat sim.out)"

echo "check: reconf-decisions refuses bad logs with status 2"
refuses() { # WHAT FILE PATTERN
  local status=0
  "$apps/reconf-decisions" --log "$2" >bad.out 2>bad.err || status=$?
  [ "$status" -eq 2 ] || fail "$1: exit $status, expected 2: $(cat bad.err)"
  [ "$(wc -l <bad.err)" -eq 1 ] && grep -q "$3" bad.err || fail "$1: $(cat bad.err)"
}
head -c 100 run.lcmlog >truncated.lcmlog
refuses "a truncated log" truncated.lcmlog "truncated"
printf 'not an LCM log, just text that is long enough' >text.lcmlog
refuses "a text file" text.lcmlog "sync word"
# a record claiming a 2^31-1 byte payload
printf '\xed\xa1\xda\x01\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\x01\x7f\xff\xff\xffX' >huge.lcmlog
refuses "a huge record" huge.lcmlog "data length"
mkfifo fifo.lcmlog
refuses "a FIFO" fifo.lcmlog "not a regular file"
refuses "a missing file" missing.lcmlog "No such file"
echo "lcm_replay: all checks passed"
