"""The body of tools/view_screenshot (run inside tools/netns): the live page
during the reference mission, saved by headless chromium."""
import pathlib
import signal
import socket
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
APPS = ROOT / "build" / "apps"
# uncertain demand (docs/scenario.md) and a vehicle whose plan carries risk
SCENARIO = str(ROOT / "scenarios" / "reference_uncertain.ini")
SEED = "3"


def main(out, at):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    procs = []
    try:
        view = subprocess.Popen([sys.executable, "-m", "reconf.view", "--port", str(port),
                                 "--scenario", SCENARIO],
                                stdout=subprocess.PIPE, text=True)
        procs.append(view)
        url = view.stdout.readline().split()[1]
        procs.append(subprocess.Popen([str(APPS / "reconfd"), "--particles", "100",
                                       "--iterations", "2000", "--seed", SEED,
                                       "--scenario", SCENARIO, "--run-seconds", "600"], stderr=subprocess.DEVNULL))
        sim = subprocess.Popen([str(APPS / "reconf-sim"), "--policy", "daemon", "--particles",
                                "100", "--iterations", "2000", "--seed", SEED,
                                "--scenario", SCENARIO, "--pace-ms", "500"], stdout=subprocess.DEVNULL)
        procs.append(sim)
        options = webdriver.ChromeOptions()
        options.binary_location = "/usr/bin/chromium"
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu",
                    "--disable-dev-shm-usage", "--window-size=1400,1000",
                    "--hide-scrollbars"):
            options.add_argument(arg)
        driver = webdriver.Chrome(service=Service(executable_path="/usr/bin/chromedriver"),
                                  options=options)
        try:
            driver.get(url)
            end = time.monotonic() + 600
            while time.monotonic() < end:
                el = driver.find_element("id", "timeline")
                if int(el.get_attribute("data-applied")) >= at:
                    break
                time.sleep(0.05)
            else:
                sys.exit("tools/view_screenshot: the mission did not reach step %d" % at)
            time.sleep(0.6)  # one more poll: the heartbeat and the latest decision
            height = driver.execute_script("return document.documentElement.scrollHeight")
            driver.set_window_size(1400, height + 200)  # the window's frame included
            time.sleep(0.6)
            driver.save_screenshot(out)
        finally:
            driver.quit()
        sim.wait(timeout=600)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                p.wait(timeout=60)
    print(f"tools/view_screenshot: {out} (the live page at step {at})")


if __name__ == "__main__":
    at = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    if not 1 <= at <= 16:
        sys.exit("tools/view_screenshot: AT must be 1 to 16")
    main(sys.argv[1], at)
