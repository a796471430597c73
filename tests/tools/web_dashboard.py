#!/usr/bin/env python3
"""afsd-web's page in headless Chromium (Selenium): run by tests/tools/test_afsd_web.cpp
(Web.DashboardInABrowser), which starts the daemon on simulated drives and two afsd-web, one taking
commands with a token and one read-only. Checks that the page shows the live omega after a change,
that the map's live point moves when U changes, that an alarm appears and is acknowledged from the
page, that a command without the token is refused and that the read-only page has no controls.
Screenshots of each step go to --screenshots. Waits for states, never a fixed time; how long the
page took to show the new omega is printed, not judged (timing belongs to bench/)."""

import argparse
import shutil
import subprocess
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

WAIT_S = 30  # an upper bound for a slow machine, not a verdict on speed


def find(program, *names):
    for name in names:
        path = shutil.which(name)
        if path:
            return path
    sys.exit(f"web_dashboard: {program} not found ({', '.join(names)}): scripts/install-deps.sh installs it")


def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = find("Chromium", "chromium", "chromium-browser")
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                "--window-size=1400,1800", "--no-first-run", "--disable-extensions"):
        options.add_argument(arg)
    return webdriver.Chrome(service=Service(find("chromedriver", "chromedriver")), options=options)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--read-only-url", required=True)
    ap.add_argument("--token-file", required=True)
    ap.add_argument("--afsd-cmd", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--screenshots", required=True)
    a = ap.parse_args()
    token = open(a.token_file, encoding="utf-8").readline().strip()

    def afsd_cmd(*args):
        subprocess.run([a.afsd_cmd, "--config", a.config, "--timeout-s", "10", *args], check=True,
                       capture_output=True)

    driver = browser()
    wait = WebDriverWait(driver, WAIT_S, poll_frequency=0.05)
    by_id = lambda i: driver.find_element(By.ID, i)

    def number(element_id, attribute=None):
        """The element's text (or attribute) as a number; NaN while it shows none ("-")."""
        e = by_id(element_id)
        try:
            return float(e.get_attribute(attribute) if attribute else e.text)
        except (TypeError, ValueError):
            return float("nan")

    shot = lambda name: driver.save_screenshot(f"{a.screenshots}/{name}.png")
    try:
        # Read-only: the page shows the rig but no controls.
        driver.get(a.read_only_url)
        wait.until(lambda d: by_id("mode").text == "read-only")
        wait.until(lambda d: by_id("omega-cmd").text != "-")
        # The lifecycle from afsd/setpoint: drives booted and enabled, feeding not yet asked for.
        wait.until(lambda d: by_id("lifecycle").text == "running, disabled")
        assert not by_id("controls").is_displayed(), "the read-only page shows the controls"
        shot("1-read-only")

        driver.get(a.url)
        wait.until(lambda d: by_id("controls").is_displayed())
        wait.until(lambda d: by_id("live-point").get_attribute("visibility") == "visible")

        # A command without the token is refused, and the page says so.
        by_id("btn-enable").click()
        wait.until(lambda d: "refused (HTTP 401)" in by_id("reply").text)
        shot("2-refused-without-token")

        by_id("token").send_keys(token)
        by_id("btn-enable").click()
        wait.until(lambda d: by_id("reply").text == "enable: accepted")

        # The live omega after a change from elsewhere (afsd-cmd).
        afsd_cmd("set", "--omega-rpm", "40", "--u-mm-s", "10")
        changed = time.monotonic()
        wait.until(lambda d: by_id("omega-asked").text == "40.0")
        asked_s = time.monotonic() - changed
        wait.until(lambda d: by_id("omega-cmd").text == "40.0")  # after the daemon's ramp
        print(f"web_dashboard: after afsd-cmd returned, the page showed omega asked 40.0 rpm in {asked_s:.2f} s "
              f"and omega_cmd 40.0 rpm (the end of the ramp) in {time.monotonic() - changed:.2f} s")
        wait.until(lambda d: abs(number("u-measured") - 10.0) < 0.05)
        wait.until(lambda d: by_id("lifecycle").text == "running")
        shot("3-omega-40-u-10")

        # The map's live point moves right when U goes up.
        x_before = number("live-point", "cx")
        by_id("set-u").send_keys("20")
        by_id("btn-set").click()
        wait.until(lambda d: by_id("reply").text == "set: accepted")
        wait.until(lambda d: number("live-point", "cx") > x_before + 50)
        shot("4-map-point-moved")

        # A rejected command raises 0xA020; it appears and is acknowledged from the page.
        by_id("set-u").clear()
        by_id("set-omega").send_keys("-5")
        by_id("btn-set").click()
        wait.until(lambda d: by_id("reply").text.startswith("set: rejected"))
        row = "#alarms tr[data-code='0xA020']"
        wait.until(lambda d: d.find_elements(By.CSS_SELECTOR, row))
        shot("5-alarm-active")
        driver.find_element(By.CSS_SELECTOR, row + " button.ack").click()
        wait.until(lambda d: not d.find_elements(By.CSS_SELECTOR, row))
        wait.until(lambda d: by_id("reply").text == "ack-alarm: accepted")
        shot("6-alarm-acknowledged")
    except Exception:
        shot("failure")
        print("web_dashboard: failed; the page's reply line:", by_id("reply").text, file=sys.stderr)
        raise
    finally:
        driver.quit()
    print("web_dashboard: all checks passed; screenshots in", a.screenshots)


if __name__ == "__main__":
    main()
