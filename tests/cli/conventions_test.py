#!/usr/bin/env python3
"""The conventions of docs/cli.md, one check each: output formats without fallbacks, `--json FILE|-` with
snake_case keys, `segue <command>: ` messages, exit statuses 0/1/2/3, unknown commands, quiet audio back
ends on a headless machine, `play --null` without starved frames, and `plugin list` widths.

    conventions_test.py <segue> <scratch dir> <source dir>
"""
import json
import os
import re
import shutil
import subprocess
import sys

segue, scratch, src = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
os.chdir(scratch)
checks = 0
failures = []


def run(*args, env=None):
    full_env = dict(os.environ)
    full_env.update(env or {})
    p = subprocess.run([segue, *args], capture_output=True, text=True, env=full_env)
    return p.returncode, p.stdout, p.stderr


def check(name, condition, detail=""):
    global checks
    checks += 1
    if not condition:
        failures.append(f"FAIL: {name}\n{detail}")


def expect(status, pattern, *args, where="both"):
    """Exit status `status`, and `pattern` found in stderr+stdout (or only in `where`)."""
    rc, out, err = run(*args)
    text = {"both": out + err, "stdout": out, "stderr": err}[where]
    check(f"segue {' '.join(args)}: exit {status}, /{pattern}/", rc == status and re.search(pattern, text),
          f"  got exit {rc}\n  stdout: {out[-1500:]}\n  stderr: {err[-1500:]}")
    return rc, out, err


def snake_case_keys(value, where="$"):
    """The first key (as a JSON path) that is not snake_case, or None."""
    if isinstance(value, dict):
        for key, item in value.items():
            if not re.fullmatch(r"[a-z][a-z0-9_]*", key):
                return f"{where}.{key}"
            bad = snake_case_keys(item, f"{where}.{key}")
            if bad:
                return bad
    elif isinstance(value, list):
        for i, item in enumerate(value):
            bad = snake_case_keys(item, f"{where}[{i}]")
            if bad:
                return bad
    return None


def json_stdout(name, *args, status=0):
    """Runs with `--json -`: stdout must be one JSON document with snake_case keys; returns it."""
    rc, out, err = run(*args)
    try:
        doc = json.loads(out)
    except ValueError as e:
        check(f"{name}: --json - gives JSON only on stdout", False, f"  {e}\n  stdout: {out[:800]}\n  stderr: {err[-800:]}")
        return None
    check(f"{name}: exit {status}", rc == status, f"  got {rc}: {err[-800:]}")
    bad = snake_case_keys(doc)
    check(f"{name}: snake_case keys", bad is None, f"  key {bad}")
    return doc


sounds = os.path.join(src, "content", "sounds")
with open("ok.json", "w") as f:
    f.write('{"segue_scene": 1, "duration_s": 0.5, "sounds": [ {"id": "k", "file": "%s/kick.wav"} ],'
            ' "events": [ {"time_s": 0.1, "play": "k"} ]}\n' % sounds)
with open("bad.json", "w") as f:
    f.write('{"segue_scene": 1, "events": [ {"time_s": 0, "play": "ghost"} ]}\n')

# --- Output formats: every extension writes its own format, the rest are refused -----------------------
containers = {"wav": ("WAV", "PCM_16"), "flac": ("FLAC", "PCM_16"), "aiff": ("AIFF", "PCM_16"),
              "caf": ("CAF", "PCM_16"), "w64": ("W64", "PCM_16"), "rf64": ("RF64", "PCM_16"),
              "au": ("AU", "PCM_16"), "ogg": ("OGG", "VORBIS"), "opus": ("OGG", "OPUS"),
              "mp3": ("MPEG", "MPEG_LAYER_III")}
for ext, (container, encoding) in containers.items():
    out_file = f"ok.{ext}"
    expect(0, r"rendered +ok\." + ext, "render", "ok.json", "-o", out_file)
    info = json_stdout(f"info --json - {out_file}", "info", "--json", "-", out_file)
    if info:
        check(f"{out_file} is {container} {encoding}", info["container"].upper().startswith(container) and
              info["encoding"].upper() == encoding, f"  got {info['container']} {info['encoding']}")
        # PCM and Vorbis/Opus keep the exact length; MP3 within one 1152-frame granule pair.
        slack = 1152 if ext == "mp3" else 0
        check(f"{out_file} holds 24000 frames", abs(info["frames"] - 24000) <= slack, f"  got {info['frames']}")
# Lossy output decodes to the same level as the WAV: a format that silently fell back would not be OGG.
wav_rms = json.loads(run("info", "--json", "-", "ok.wav")[1])["rms_dbfs"]
for ext in ("ogg", "opus", "mp3"):
    rms = json.loads(run("info", "--json", "-", f"ok.{ext}")[1])["rms_dbfs"]
    check(f"ok.{ext} RMS within 1 dB of the WAV's ({wav_rms:.2f} dBFS)", abs(rms - wav_rms) < 1.0, f"  got {rms}")

for ext in ("ogg", "opus", "mp3"):
    run("render", "ok.json", "-o", f"again.{ext}")
    check(f"ok.{ext} is bit-identical from run to run", open(f"ok.{ext}", "rb").read() == open(f"again.{ext}", "rb").read())
expect(2, r"^segue render: .*does not write \.xyz", "render", "ok.json", "-o", "x.xyz", where="stderr")
expect(2, r"no extension", "render", "ok.json", "-o", "noext")
expect(0, r"rendered +noext", "render", "ok.json", "-o", "noext", "--format", "wav")
expect(2, r"x\.flac is a \.flac file but --format says wav", "render", "ok.json", "-o", "x.flac", "--format", "wav")
expect(2, r"--bits 24: ogg is lossy", "render", "ok.json", "-o", "x.ogg", "--bits", "24")
expect(2, r"Opus stores .* not 44100 Hz", "render", "ok.json", "-o", "x.opus", "--sample-rate", "44100")
expect(2, r"flac 32f is not possible", "render", "ok.json", "-o", "x.flac", "--bits", "32f")
expect(2, r"^segue render: --seconds: expected seconds > 0, found .-1.", "render", "ok.json", "-o", "x.wav", "--seconds", "-1", where="stderr")
expect(2, r"--seconds", "render", "ok.json", "-o", "x.wav", "--seconds", "0")
expect(2, r"--interpolation", "render", "ok.json", "-o", "x.wav", "--interpolation", "best")
expect(2, r"^segue stretch: -o x\.mp3: stretch writes tagged WAV", "stretch",
       os.path.join(src, "content", "loops", "drums-100bpm.wav"), "--bpm", "120", "-o", "x.mp3", where="stderr")
for left in ("x.xyz", "x.flac", "x.ogg", "x.opus", "x.wav", "x.mp3"):
    check(f"a refused render leaves no {left}", not os.path.exists(left))

# --- --json FILE and --json -, snake_case everywhere ----------------------------------------------------
expect(0, r"rendered", "render", "ok.json", "-o", "j.wav", "--json", "summary.json")
with open("summary.json") as f:
    summary = json.load(f)
check("render --json FILE: frames", summary.get("frames") == 24000, f"  got {summary.get('frames')}")
check("render --json FILE: snake_case keys", snake_case_keys(summary) is None, f"  {snake_case_keys(summary)}")
rc, out, err = run("render", "ok.json", "-o", "j2.wav", "--json", "-")
check("render --json -: JSON on stdout, report on stderr",
      rc == 0 and json.loads(out)["frames"] == 24000 and "rendered" in err and "rendered" not in out,
      f"  exit {rc}\n  stdout: {out[:500]}\n  stderr: {err[:500]}")
expect(0, r"frames +24000", "info", "ok.wav", "--json", "info.json")
check("info --json FILE writes the file", os.path.exists("info.json") and json.load(open("info.json"))["frames"] == 24000)
expect(0, r"^A ", "compare", "ok.wav", "j.wav", "--json", "compare.json", where="stdout")
compare = json.load(open("compare.json"))
check("compare --json FILE: identical, snake_case", compare["identical"] is True and snake_case_keys(compare) is None,
      f"  {compare}")
rc, out, err = run("render", "ok.json", "-o", "loud.wav", "--seed", "99")
doc = json_stdout("compare --json - on a difference", "compare", "ok.wav", "loud.wav", "--json", "-", status=1)
if doc:
    check("compare JSON: max_abs_diff > 0, pass false", doc["max_abs_diff"] > 0 and doc["pass"] is False, f"  {doc}")
score = os.path.join(src, "content", "score.json")
json_stdout("music report --json -", "music", "report", score, "--hours", "0.2", "--json", "-")
json_stdout("music bank-report --json -", "music", "bank-report", os.path.join(src, "content", "slots.json"),
            "--hours", "0.2", "--json", "-")
json_stdout("plugin list --json -", "plugin", "list", "--json", "-")

# --- Exit statuses and message prefixes -----------------------------------------------------------------
expect(3, r"^segue render: .*bad\.json.*/events/0/play.*ghost", "render", "bad.json", "-o", "x.wav", where="stderr")
expect(3, r"^segue render: .*absent\.json", "render", "absent.json", "-o", "x.wav", where="stderr")
expect(3, r"^segue info: .*absent\.wav", "info", "absent.wav", where="stderr")
expect(3, r"^segue compare: .*absent\.wav", "compare", "ok.wav", "absent.wav", where="stderr")
expect(1, r"FAIL", "compare", "ok.wav", "loud.wav")
expect(2, r"^segue render: .*--block-size", "render", "ok.json", "-o", "x.wav", "--block-size", "0", where="stderr")
expect(2, r"^segue render: .*--no-such-option", "render", "ok.json", "-o", "x.wav", "--no-such-option", where="stderr")
expect(2, r"^segue: unknown command 'frobnicate' \(expected one of: .*render, play, ", "frobnicate", where="stderr")
expect(2, r"^segue loop: unknown command 'info' \(expected one of: tag", "loop", "info", where="stderr")
expect(2, r"^segue: A subcommand is required", where="stderr")
expect(2, r"^segue music: A subcommand is required", "music", where="stderr")
expect(0, r"segue 0\.1", "--version")

# --- One way to load a scene: a mistake in any section refuses it in every command, with one message -----
# score.json with a banks section holding an unknown key: the music is fine, the banks are not.
with open(os.path.join(src, "content", "score.json")) as f:
    scene_doc = json.load(f)
for sound in scene_doc["sounds"]:
    sound["file"] = os.path.join(src, "content", sound["file"])
scene_doc["banks"] = {"bogus": 1, "banks": [{"id": "b", "variations": [scene_doc["sounds"][0]["id"]]}]}
with open("bad-banks.json", "w") as f:
    json.dump(scene_doc, f)
bad_banks = r"bad-banks\.json: /banks/bogus: unknown key 'bogus'; expected one of seed, clock, groups, banks, events, duration_s"
messages = {}
for status, command, args in [(3, "render", ["render", "bad-banks.json", "-o", "bb.wav", "--seconds", "1"]),
                              (3, "play", ["play", "bad-banks.json", "--null", "--seconds", "1"]),
                              (3, "music report", ["music", "report", "bad-banks.json", "--hours", "0.01"]),
                              (3, "music bank-report", ["music", "bank-report", "bad-banks.json", "--hours", "0.01"]),
                              (2, "bench music", ["bench", "music", "--quick", "--score", "bad-banks.json"]),
                              (2, "bench banks", ["bench", "banks", "--quick", "--scene", "bad-banks.json"])]:
    rc, out, err = expect(status, "^segue " + command + ": scene-schema: .*" + bad_banks + "$", *args, where="stderr")
    messages[command] = err.strip().split(": ", 1)[-1]
check("every command refuses bad-banks.json with the same message", len(set(messages.values())) == 1,
      "  " + "\n  ".join(f"{c}: {m}" for c, m in messages.items()))
check("a refused render leaves no bb.wav", not os.path.exists("bb.wav"))

# --- Headless: no ALSA/JACK noise unless --verbose; play suggests --null; --null does not starve -------
# An empty HOME: ALSA's own configuration only (no ~/.asoundrc), as on a fresh headless machine.
home = os.path.join(scratch, "home")
os.makedirs(home)
noise = re.compile(r"ALSA lib|jack|JackShm|Cannot connect to server", re.IGNORECASE)
p = subprocess.run([segue, "devices"], capture_output=True, text=True, env=dict(os.environ, HOME=home))
check("devices: exit 0 and no ALSA/JACK lines on stderr", p.returncode == 0 and not noise.search(p.stderr),
      f"  exit {p.returncode}, stderr {len(p.stderr.splitlines())} lines: {p.stderr[:600]}")
p = subprocess.run([segue, "devices", "--verbose"], capture_output=True, text=True, env=dict(os.environ, HOME=home))
check("devices --verbose: exit 0", p.returncode == 0, f"  exit {p.returncode}")
expect(3, r"(?s)^segue play: .*no-such-device.*segue play --null", "play", "ok.json", "--device", "no-such-device",
       where="stderr")
expect(2, r"--null.*excludes|excludes.*--null|--device", "play", "ok.json", "--null", "--device", "x")
demo = os.path.join(src, "content", "demo.json")
expect(0, r"played [0-9.]+ s, [0-9]+ voices, 0 underruns, 0 starved stream frames", "play", demo, "--null",
       "--seconds", "1")

# --- plugin list: readable rows, whole URIs with --wide -------------------------------------------------
rc, out, err = run("plugin", "list")
rows = out.splitlines()
lv2_rows = [line for line in rows if re.match(r"^(effect|generator|instrument|analyzer|unknown) ", line)]
check("plugin list: every row fits in 120 columns, LV2 rows included",
      rc == 0 and lv2_rows and all(len(r) <= 120 for r in rows),
      "  " + "\n  ".join(r for r in rows if len(r) > 120)[:1000])
rc_w, wide, _ = run("plugin", "list", "--wide")
long_uris = [u for u in re.findall(r"(\S+://\S+)", wide) if len(u) > 44]
check("plugin list --wide: some URI longer than 44 characters, whole", rc_w == 0 and long_uris,
      f"  wide output: {wide[:600]}")
if long_uris:
    check(f"plugin list (not wide): {long_uris[0]} cut in the middle", long_uris[0] not in out and
          (long_uris[0][:19] + "...") in out)

for f in failures:
    print(f)
print(f"{checks - len(failures)} of {checks} checks passed")
sys.exit(1 if failures else 0)
