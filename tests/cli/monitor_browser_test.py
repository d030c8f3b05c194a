#!/usr/bin/env python3
"""`segue monitor --null` in a real browser (ctest label "browser"): the monitor plays content/score.json
on the null output and serves its page on 127.0.0.1 (--port 0: a free port, printed); /state.json is
read directly, then headless Chromium loads the page, runs its polling for 3 s of virtual time and dumps
the DOM, which must show the current cue (a cue of the score, as /state.json says), the master meter
above -60 dBFS, and more than one state document received. Exit 77 (skipped) without chromium or without
a monitor in this build; CI installs chromium (tools/bootstrap.sh), so there it runs.

    monitor_browser_test.py <segue> <scratch dir> <source dir>
"""
import html
import json
import os
import re
import shutil
import subprocess
import sys
import time
import urllib.request

segue, scratch, src = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
chromium = shutil.which("chromium") or shutil.which("chromium-browser")
if not chromium:
    print("SKIP: chromium is not installed (Debian package chromium)")
    sys.exit(77)
checks, failures = 0, []


def check(name, condition, detail=""):
    global checks
    checks += 1
    if not condition:
        failures.append(f"FAIL: {name}\n  {detail}")


score = os.path.join(src, "content", "score.json")
cues = {c["id"] for c in json.load(open(score))["music"]["cues"]}
monitor = subprocess.Popen([segue, "monitor", score, "--null", "--port", "0", "--seconds", "120"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
url = None
deadline = time.time() + 30
while time.time() < deadline:
    line = monitor.stdout.readline()
    if not line:
        break
    m = re.match(r"monitor +(http://127\.0\.0\.1:(\d+)/)", line)
    if m:
        url = m.group(1)
        break
if url is None:
    monitor.kill()
    err = monitor.stderr.read()
    if "built without cpp-httplib" in err:
        print("SKIP: this segue has no monitor (built without libcpp-httplib-dev)")
        sys.exit(77)
    print("FAIL: segue monitor printed no URL\n" + err[-800:])
    sys.exit(1)

try:
    time.sleep(1.5)  # some music plays
    state = json.load(urllib.request.urlopen(url + "state.json", timeout=10))
    check("/state.json: time goes on (> 1 s rendered)", state["time_s"] > 1.0, str(state["time_s"]))
    check("/state.json: master first among the buses", state["buses"][0]["name"] == "master", str(state["buses"][:1]))
    check("/state.json: the master meter moved (peak > 0.001)", state["buses"][0]["peak"] > 0.001,
          str(state["buses"][0]))
    check("/state.json: a cue of the score plays", state["music"]["cue"] in cues, str(state["music"]))
    check("/state.json: voices playing", state["voices"]["real"] >= 1, str(state["voices"]))
    check("/state.json: bars heard", state["music"]["bar"] >= 1 and any(e["type"] == "bar" for e in state["events"]),
          str(state["music"]))
    page = urllib.request.urlopen(url, timeout=10).read().decode()
    check("/: the page polls /state.json", "/state.json" in page and "<canvas" in page)

    profile = os.path.join(scratch, "profile")
    p = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                        "--no-first-run", "--user-data-dir=" + profile, "--virtual-time-budget=3000",
                        "--dump-dom", url], capture_output=True, text=True, timeout=120)
    dom = p.stdout
    check("chromium: exit 0 and a DOM", p.returncode == 0 and "<body" in dom, f"{p.returncode}: {p.stderr[-800:]}")
    cue = re.search(r'id="cue"[^>]*>([^<]*)<', dom)
    shown = html.unescape(cue.group(1)) if cue else None
    check("DOM: #cue names a cue of the score", shown in cues, str(shown))
    now = json.load(urllib.request.urlopen(url + "state.json", timeout=10))
    check("DOM: #cue is the cue /state.json says (or the one before it)",
          shown in (now["music"]["cue"], state["music"]["cue"]) or any(
              e["type"] == "cue_start" and e["text"] == shown for e in now["events"]), f"{shown} vs {now['music']}")
    master = re.search(r'<div class="meter" data-bus="master" data-peak="([0-9.]+)" data-max-peak="([0-9.]+)"', dom)
    check("DOM: a meter for the master", master is not None, dom[:2000])
    if master:
        check("DOM: the master meter moved (largest peak seen > 0.001, i.e. above -60 dBFS)",
              float(master.group(2)) > 0.001, master.group(0))
    meters = re.findall(r'class="meter" data-bus="([^"]+)"', dom)
    check("DOM: one meter per bus of /state.json", sorted(meters) == sorted(b["name"] for b in now["buses"]),
          f"{meters}")
    polls = re.search(r'id="polls">(\d+)<', dom)
    check("DOM: more than one state document received", polls is not None and int(polls.group(1)) >= 2,
          polls.group(0) if polls else "no #polls")
    barbeat = re.search(r'id="barbeat"[^>]*>(\d+):(\d)<', dom)
    check("DOM: bar:beat shown", barbeat is not None and 1 <= int(barbeat.group(2)) <= 4,
          barbeat.group(0) if barbeat else "none")
finally:
    monitor.send_signal(2)  # SIGINT: the monitor stops its output and server and reports
    try:
        out, err = monitor.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        monitor.kill()
        out, err = monitor.communicate()
check("SIGINT: the monitor exits 0 and reports what it played", monitor.returncode == 0 and "played " in out,
      f"{monitor.returncode}: {out[-300:]} {err[-300:]}")

for f in failures:
    print(f)
print(f"{checks - len(failures)} of {checks} checks passed")
sys.exit(1 if failures else 0)
