"""reconf.view, the live page (docs/deployment.md, "The live page"): its
bounded decoding and quartiles, its flags, its HTTP server, and the page in
Debian's headless chromium (Selenium) while reconfd and reconf-sim --policy
daemon run a mission over LCM udpm:// in this private network namespace.
Run by tools/test: tools/netns build/pyvenv/bin/python -m pytest -q tests/python
"""

import csv
import http.client
import os
import pathlib
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import reconf
from reconf import lcmtypes
from reconf.view import bounded, weighted_quartiles
from reconf.view.state import ViewState

ROOT = pathlib.Path(__file__).resolve().parents[2]
APPS = pathlib.Path(os.environ.get("RECONF_APPS", ROOT / "build" / "apps"))
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
SPEEDS = [4.4, 5.0, 6.1, 5.6, 4.8, 6.1]
SAFETY_S = 300  # a safety net for slow machines, never a verdict on speed
XSS = "<img src=x onerror=alert(1)>"


def until(what, check, timeout=SAFETY_S, every=0.1):
    """Poll `check` until it returns something true; fail after `timeout`."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = check()
        if value:
            return value
        time.sleep(every)
    pytest.fail(f"gave up waiting for {what} after {timeout} s")


# --- bounded decoding, quartiles, state (no network) ---

def test_the_schemas_are_the_generated_types_fields():
    for name, fields in bounded.SCHEMAS.items():
        assert [f[0] for f in fields] == list(getattr(lcmtypes, name).__slots__), name


def filled_decision():
    d = lcmtypes.decision_t()
    d.mission_id, d.step, d.configuration, d.configuration_name = "m", 2, 7, "E1+E2/M2"
    d.unit_count, d.unit_on = 4, [1, 1, 0, 1]
    d.plan_steps, d.plan_configuration, d.plan_risk = 2, [7, 3], [0.1, 0.2]
    d.alternative_count = 2
    d.alternative_configuration, d.alternative_visits = [3, 7], [10, 90]
    d.alternative_value, d.alternative_continuation_risk = [-1.0, -0.5], [0.4, 0.3]
    d.alternative_continuation_success, d.alternative_exact = [0.6, 0.7], [0, 1]
    d.status_text = ""
    return d


def test_a_well_formed_message_passes_and_a_bad_one_is_refused_before_decoding():
    raw = filled_decision().encode()
    assert bounded.decode("decision_t", raw).configuration_name == "E1+E2/M2"
    with pytest.raises(bounded.Rejected, match="trailing"):
        bounded.check("decision_t", raw + b"\0")
    with pytest.raises(bounded.Rejected, match="fingerprint"):
        bounded.check("status_t", raw)
    with pytest.raises(bounded.Rejected, match="above"):
        bounded.check("status_t", b"\0" * (bounded.max_bytes("status_t") + 1))
    # an estimate of 0 particles claiming 2^31-1 state dimensions: lcm-gen's
    # decoder would loop that many times; the bounds refuse it at once
    h = lcmtypes.health_estimate_t()
    h.mission_id = "m"
    raw = bytearray(h.encode())
    at = 8 + 16 + 4 + 2 + 4 + 8 + 4  # header, two int64, "m\0", step, fingerprint, count
    raw[at:at + 4] = struct.pack(">i", 2**31 - 1)
    with pytest.raises(bounded.Rejected, match="state_dim"):
        bounded.check("health_estimate_t", bytes(raw))
    # a string claiming more bytes than the packet has
    raw = bytearray(h.encode())
    raw[24:28] = struct.pack(">I", 1000)
    with pytest.raises(bounded.Rejected, match="mission_id"):
        bounded.check("health_estimate_t", bytes(raw))


def test_quartiles_with_equal_weights_are_the_librarys_and_weights_move_them():
    x = np.random.default_rng(1).normal(size=101)
    assert weighted_quartiles(x, None) == pytest.approx(np.percentile(x, [25, 50, 75]))
    assert weighted_quartiles(x, np.ones(101)) == pytest.approx(np.percentile(x, [25, 50, 75]))
    # nearly all weight on the 30th smallest value: the median goes to it,
    # the other quartiles halfway to its neighbours
    xs = np.sort(x)
    w = np.full(101, 1e-9)
    w[np.argsort(x)[29]] = 1.0
    q = weighted_quartiles(x, w)
    assert q[1] == pytest.approx(xs[29], rel=1e-6)
    assert q[0] == pytest.approx((xs[28] + xs[29]) / 2, rel=1e-5)
    assert q[2] == pytest.approx((xs[29] + xs[30]) / 2, rel=1e-5)


def test_the_state_names_configurations_from_the_scenario_only_for_its_system():
    from reconf.view.__main__ import names_of
    names = names_of(None)
    sc = reconf.Scenario()
    assert names["configurations"] == list(sc.configurations)
    # the reference's motors fail at eccentricity 10 (docs/scenario.md)
    assert [r[1] for r in names["wear_ranges"] if r][-1] == 10.0
    state = ViewState(names, clock=lambda: 100.0)
    d = filled_decision()
    d.system_fingerprint = 12345
    state.receive("RECONF_DECISION", d.encode())
    snap = state.snapshot()
    assert snap["system"]["configurations"][7] == "E1+E2/M2"  # learned from the message
    assert snap["system"]["source"].startswith("messages")
    fp = sc.fingerprint
    d.system_fingerprint = fp - (1 << 64) if fp >= 1 << 63 else fp
    state.receive("RECONF_DECISION", d.encode())
    snap = state.snapshot()
    assert snap["system"]["source"] == "scenario"
    assert snap["system"]["configurations"] == list(sc.configurations)
    assert snap["decision"]["alternatives"][1]["visits"] == 90
    assert snap["no_heartbeat"] and snap["refused"] == 0
    state.receive("RECONF_STATUS", b"\0" * 64)
    assert state.snapshot()["refused"] == 1


def test_an_estimate_with_odd_values_is_drawn_without_them():
    state = ViewState({}, clock=lambda: 0.0)
    m = lcmtypes.mission_t()
    m.mission_id, m.total_steps, m.speed_count, m.speed_mps = "m", 2, 2, [4.0, float("nan")]
    state.receive("RECONF_MISSION", m.encode())
    h = lcmtypes.health_estimate_t()
    h.mission_id, h.step, h.particle_count, h.state_dim = "m", 1, 3, 1
    h.states, h.params = [[1.0, float("nan"), 3.0]], []
    h.weight_count, h.weights = 2, [0.5, 0.5]  # not one per particle: ignored
    state.receive("RECONF_HEALTH", h.encode())
    snap = state.snapshot()
    assert snap["quartiles"] == {"1": [[1.5, 2.0, 2.5]]}  # the NaN particle left out
    assert snap["mission"]["speed"] == [4.0, None] and snap["refused"] == 0
    import json
    json.dumps(snap, allow_nan=False)  # what the server sends


def test_the_heartbeat_goes_silent_after_three_seconds():
    now = [0.0]
    state = ViewState({}, clock=lambda: now[0])
    state.receive("RECONF_STATUS", lcmtypes.status_t().encode())
    assert not state.snapshot()["no_heartbeat"]
    now[0] = 3.01
    assert state.snapshot()["no_heartbeat"] and state.snapshot()["silent"]


def test_a_view_started_after_the_mission_takes_it_from_the_heartbeat():
    state = ViewState({}, clock=lambda: 0.0)
    st = lcmtypes.status_t()
    st.alive, st.mission_known, st.mission_id, st.mission_steps = True, True, "late", 6
    st.last_error = ""
    state.receive("RECONF_STATUS", st.encode())
    d = filled_decision()
    d.mission_id = "late"
    state.receive("RECONF_DECISION", d.encode())
    rows = state.snapshot()["timeline"]
    assert [r["kind"] for r in rows] == ["unknown"] * 2 + ["applied", "planned"] + \
        ["unknown"] * 2
    assert rows[2]["name"] == "E1+E2/M2" and rows[3]["configuration"] == 3


def test_the_view_serves_on_an_inherited_socket():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(4)
        port = s.getsockname()[1]
        proc = subprocess.Popen([sys.executable, "-m", "reconf.view", "--listen-fd",
                                 str(s.fileno())], pass_fds=(s.fileno(),),
                                stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().startswith(f"reconf.view: http://127.0.0.1:{port}/")
        assert get(port, "/")[0] == 200
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 0


@pytest.mark.parametrize("flags, says", [
    (["--port", "0"], "--port: '0' is not a port from 1 to 65535"),
    (["--port", "65536"], "--port: '65536' is not a port"),
    (["--port", "80x"], "--port: '80x'"),
    (["--lcm-url", "http://example.com"], "--lcm-url: 'http://example.com' is not an LCM URL"),
    (["--scenario", "/nonexistent.ini"], "--scenario: /nonexistent.ini"),
    (["--bogus"], "unrecognized arguments: --bogus"),
    (["--listen-fd", "2"], "--listen-fd: '2' is not a file descriptor from 3 to 1023"),
    (["--listen-fd", "900"], "--listen-fd: 900 is not a socket"),
    (["--listen-fd", "900", "--port", "8000"], "--listen-fd and --port exclude each other"),
])
def test_a_bad_flag_exits_2_naming_it(flags, says):
    proc = subprocess.run([sys.executable, "-m", "reconf.view"] + flags,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert says in proc.stderr


def test_the_page_files_ship_in_the_installed_package():
    import reconf.view
    static = pathlib.Path(reconf.view.__file__).parent / "static"
    for name in ("index.html", "view.js", "view.css"):
        text = (static / name).read_text()
        assert "http://" not in text.replace("http://www.w3.org/2000/svg", "")
        assert "https://" not in text
    js = (static / "view.js").read_text()
    for sink in (".innerHTML", ".outerHTML", "insertAdjacentHTML", "document.write", "eval("):
        assert sink not in js, sink  # text goes through textContent only


# --- the running view ---

def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def view(tmp_path_factory):
    """python -m reconf.view on a free port, with the 6-step scenario."""
    tmp = tmp_path_factory.mktemp("view")
    scenario = tmp / "six.ini"
    scenario.write_text("[mission]\nspeeds_mps = " + ", ".join(map(str, SPEEDS)) + "\n")
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "reconf.view", "--port", str(port),
                             "--scenario", str(scenario)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    assert line.startswith(f"reconf.view: http://127.0.0.1:{port}/"), proc.stderr.read()
    yield {"port": port, "url": f"http://127.0.0.1:{port}/", "scenario": scenario, "tmp": tmp}
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 0


def get(port, path, host=None):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    conn.request("GET", path, headers={"Host": host or f"127.0.0.1:{port}"})
    r = conn.getresponse()
    return r.status, r.getheader("Content-Security-Policy"), r.read()


def test_the_server_serves_its_files_and_refuses_the_rest(view):
    port = view["port"]
    status, csp, body = get(port, "/")
    assert status == 200 and b"/view.js" in body and "script-src 'self'" in csp
    assert get(port, "/state.json")[0] == 200
    assert get(port, "/../etc/passwd")[0] == 404
    assert get(port, "/static/index.html")[0] == 404
    assert get(port, "/", host="attacker.example:80")[0] == 421  # DNS rebinding


def test_idle_connections_beyond_the_cap_are_closed_and_the_page_still_answers(view):
    from reconf.view.server import MAX_CONCURRENT
    port = view["port"]
    idle = [socket.create_connection(("127.0.0.1", port), timeout=60)
            for _ in range(MAX_CONCURRENT)]
    try:
        extra = socket.create_connection(("127.0.0.1", port), timeout=60)
        assert extra.recv(1) == b""  # closed by the server without an answer
        extra.close()
    finally:
        for s in idle:
            s.close()

    def answers():
        try:
            return get(port, "/")[0] == 200
        except OSError:  # a slot not yet given back: closed again
            return False
    until("the page answering again", answers)


@pytest.fixture(scope="module")
def browser():
    assert os.access(CHROMIUM, os.X_OK), f"{CHROMIUM} missing: run tools/setup"
    assert os.access(CHROMEDRIVER, os.X_OK), f"{CHROMEDRIVER} missing: run tools/setup"
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM  # never Selenium Manager's download
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1100"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


class Decisions:
    """reconfd's decisions as this test receives them over LCM."""

    def __init__(self):
        import lcm
        self.lc = lcm.LCM()
        self.by_step = {}
        self.lc.subscribe("RECONF_DECISION", self._on)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _on(self, channel, raw):
        d = bounded.decode("decision_t", raw)
        self.by_step[d.step] = d.configuration_name

    def _run(self):
        while not self.stop.is_set():
            self.lc.handle_timeout(100)


def text(driver, element_id):
    from selenium.webdriver.common.by import By
    return driver.find_element(By.ID, element_id).text


def attr(driver, element_id, name):
    from selenium.webdriver.common.by import By
    return driver.find_element(By.ID, element_id).get_attribute(name)


def shown_step(driver):
    """(applied steps, step, configuration) as the page shows them, read in
    one script: the page's redraw cannot come between the three."""
    return tuple(driver.execute_script(
        "const t = id => document.getElementById(id);"
        "return [Number(t('timeline').dataset.applied), t('step').textContent,"
        " t('configuration').textContent];"))


def test_the_page_follows_a_mission_and_sees_reconfd_stop(view, browser, tmp_path):
    driver = browser
    decisions = Decisions()
    driver.get(view["url"])
    until("the page's first poll", lambda: attr(driver, "banner", "data-state") == "silent")
    assert attr(driver, "health-state", "data-state") == "no-heartbeat"
    assert "no heartbeat" in text(driver, "health-state")

    daemon = subprocess.Popen([str(APPS / "reconfd"), "--particles", "40", "--iterations", "800",
                               "--seed", "3", "--run-seconds", "900"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        until("reconfd's heartbeat on the page",
              lambda: attr(driver, "health-state", "data-state") == "alive")
        sim = subprocess.Popen([str(APPS / "reconf-sim"), "--policy", "daemon", "--scenario",
                                str(view["scenario"]), "--particles", "40", "--iterations", "800",
                                "--seed", "3", "--csv", str(tmp_path / "sim.csv"),
                                # a step every 1.2 s at least: the page, polled every
                                # 0.4 s, can be seen growing (a slower machine only
                                # makes the steps longer)
                                "--pace-ms", "1200"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        seen = []  # (applied steps, step shown, configuration shown), as they change
        end = time.monotonic() + SAFETY_S
        while time.monotonic() < end:
            now = shown_step(driver)
            if not seen or now != seen[-1]:
                seen.append(now)
            if now[0] == len(SPEEDS) and sim.poll() is not None:
                break
            time.sleep(0.05)
        out, err = sim.communicate(timeout=SAFETY_S)
        assert sim.returncode == 0, err
        counts = [s[0] for s in seen]
        assert counts[-1] == len(SPEEDS), seen
        assert counts == sorted(counts), f"the timeline shrank: {seen}"
        assert len(set(c for c in counts if 0 < c < len(SPEEDS))) >= 2, \
            f"the timeline did not grow step by step: {seen}"
        # what the page showed is what reconfd published for that step
        for applied, step, name in seen:
            if step != "-":
                assert decisions.by_step[int(step)] == name, (seen, decisions.by_step)
        rows = list(csv.DictReader(open(tmp_path / "sim.csv")))
        last = rows[-1]
        # (reconf-sim counts steps from 1, the messages from 0)
        assert int(seen[-1][1]) == int(last["step"]) - 1 == len(SPEEDS) - 1
        assert seen[-1][2] == last["configuration"], (seen[-1], last)
        assert text(driver, "mission-id") != "-"
        assert len(driver.find_element("id", "alternatives").find_elements("tag name", "tr")) > 1
        assert "fails" in text(driver, "units")  # the scenario's failure levels are drawn
    finally:
        daemon.send_signal(signal.SIGTERM)
        daemon.wait(timeout=SAFETY_S)
        decisions.stop.set()
    until("the health panel's no-heartbeat state",
          lambda: attr(driver, "health-state", "data-state") == "no-heartbeat")
    assert "no heartbeat" in text(driver, "health-state")
    until("the silence banner", lambda: "nothing heard for" in text(driver, "banner"))


def test_a_mission_id_with_markup_shows_as_text(view, browser):
    import lcm
    from selenium.common.exceptions import NoAlertPresentException
    driver = browser
    driver.get(view["url"])
    m = lcmtypes.mission_t()
    m.mission_id, m.total_steps, m.first_step = XSS, 3, 0
    m.speed_count, m.speed_mps = 3, [4.0, 5.0, 6.0]
    lc = lcm.LCM()

    def shown():
        lc.publish("RECONF_MISSION", m.encode())
        return text(driver, "mission-id") == XSS
    until("the mission id on the page", shown, every=0.5)
    assert driver.find_elements("tag name", "img") == []
    with pytest.raises(NoAlertPresentException):
        driver.switch_to.alert.text
    assert attr(driver, "timeline", "data-steps") == "3"
