#!/usr/bin/env python3
"""`segue render` of a scene with "layout": "5.1" (docs/cli.md#downmix-segue-render---downmix): 6 channels
in a WAVE_FORMAT_EXTENSIBLE file with the channel mask 0x60F at byte 40, the summary's layout lines and
JSON keys; `--downmix stereo` and `--downmix mono` against the ITU-R BS.775 formulas applied to the 5.1
render, frame by frame; and the refusals (an upmix, --downmix-lfe-db alone, Ogg Vorbis in 5.1, a scene
whose channels contradict its layout).

    render_layout_test.py <segue> <scratch dir> <source dir>
"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys

segue, scratch, src = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
checks, failures = 0, []
scene = os.path.join(src, "tests", "golden", "scenes", "layout-surround51.json")
K = 0.5 ** 0.5  # BS.775's 0.7071


def check(name, condition, detail=""):
    global checks
    checks += 1
    if not condition:
        failures.append(f"FAIL: {name}\n  {detail}")


def run(*args):
    p = subprocess.run([segue, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def read_wav(path):
    """(format tag, channels, channel mask or None, frames as lists of floats) of a 32-bit float WAV."""
    data = open(path, "rb").read()
    assert data[0:4] == b"RIFF" and data[8:12] == b"WAVE", path
    at, fmt, samples = 12, None, None
    while at + 8 <= len(data):
        cid, size = data[at:at + 4], struct.unpack_from("<I", data, at + 4)[0]
        if cid == b"fmt ":
            fmt = (at, size)
        elif cid == b"data":
            samples = data[at + 8:at + 8 + size]
        at += 8 + size + (size & 1)
    tag, channels = struct.unpack_from("<HH", data, fmt[0] + 8)
    mask = struct.unpack_from("<I", data, fmt[0] + 8 + 20)[0] if tag == 0xFFFE else None
    values = struct.unpack(f"<{len(samples) // 4}f", samples)
    frames = [values[i:i + channels] for i in range(0, len(values), channels)]
    return tag, channels, mask, fmt[0], frames


def render(name, *args):
    out, summary = os.path.join(scratch, name + ".wav"), os.path.join(scratch, name + ".json")
    rc, stdout, stderr = run("render", scene, "-o", out, "--bits", "32f", "-q", "--json", summary, *args)
    check(f"{name}: exit 0", rc == 0, stderr[-800:])
    if rc != 0:
        return None, None, ""
    with open(summary) as f:
        return read_wav(out), json.load(f), stdout


# The scene's own layout.
wav, summary, stdout = render("surround")
if wav:
    tag, channels, mask, fmt_at, surround = wav
    check("5.1: WAVE_FORMAT_EXTENSIBLE, 6 channels", tag == 0xFFFE and channels == 6, f"tag {tag:#x}, {channels} ch")
    check("5.1: the fmt chunk is the first, its mask at byte 40", fmt_at == 12, f"fmt at {fmt_at}")
    check("5.1: dwChannelMask 0x60F", mask == 0x60F, f"mask {mask}")
    check("5.1: the summary's channels and layout", summary["channels"] == 6 and summary["layout"] == "5.1" and
          summary["scene_layout"] == "5.1", str(summary))
    check("5.1: the layout line", "layout     5.1 (L R C LFE Ls Rs)\n" in stdout, stdout)
    check("5.1: 2 s at 24 kHz", len(surround) == 48000, str(len(surround)))
    front = sum(abs(f[0]) + abs(f[1]) for f in surround)
    check("5.1: the 2D voices play on L and R", front > 100.0, str(front))
    # Channels 2..5 get nothing from 2D voices.
    check("5.1: C, LFE, Ls and Rs are silent", all(f[c] == 0.0 for f in surround for c in range(2, 6)))

    formulas = {
        "stereo": (2, 0x3, lambda x: (x[0] + K * x[2] + K * x[4], x[1] + K * x[2] + K * x[5])),
        "mono": (1, 0x4, lambda x: (K * x[0] + K * x[1] + x[2] + 0.5 * x[4] + 0.5 * x[5],)),
    }
    for target, (count, expected_mask, formula) in formulas.items():
        wav, summary, stdout = render("downmix-" + target, "--downmix", target)
        if not wav:
            continue
        tag, channels, mask, _, folded = wav
        check(f"--downmix {target}: {count} channels, mask {expected_mask:#x}", channels == count and
              mask == expected_mask, f"{channels} ch, mask {mask}")
        check(f"--downmix {target}: the summary", summary["channels"] == count and summary["layout"] == target and
              summary["scene_layout"] == "5.1", str(summary))
        check(f"--downmix {target}: the layout line names the LFE",
              re.search(r"downmixed to \S+ \(.*\) \(ITU-R BS\.775; LFE dropped\)", stdout), stdout)
        check(f"--downmix {target}: as many frames", len(folded) == len(surround))
        worst = max(abs(y - e) for x, f in zip(surround, folded) for y, e in zip(f, formula(x)))
        check(f"--downmix {target}: BS.775 frame by frame within 1e-6", worst <= 1e-6, f"worst {worst}")

    wav, summary, stdout = render("downmix-lfe", "--downmix", "stereo", "--downmix-lfe-db", "-10")
    check("--downmix-lfe-db: the layout line says the LFE is added", "LFE added at --downmix-lfe-db" in stdout, stdout)

# Refusals.
rc, out, err = run("render", scene, "-o", os.path.join(scratch, "x.wav"), "--downmix", "quad")
check("--downmix quad: exit 2", rc == 2, err)
rc, out, err = run("render", scene, "-o", os.path.join(scratch, "x.wav"), "--downmix-lfe-db", "-6")
check("--downmix-lfe-db alone: exit 2 with the reason",
      rc == 2 and "segue render: --downmix-lfe-db: only with --downmix mono or stereo" in err, err)
rc, out, err = run("render", scene, "-o", os.path.join(scratch, "x.ogg"))
check("5.1 to Ogg Vorbis: exit 2 with the reason", rc == 2 and "Ogg Vorbis cannot store 5.1" in err, err)
mono = os.path.join(scratch, "mono.json")
with open(mono, "w") as f:
    f.write('{"segue_scene": 1, "channels": 1, "duration_s": 0.1}')
rc, out, err = run("render", mono, "-o", os.path.join(scratch, "x.wav"), "--downmix", "stereo")
check("--downmix stereo of a mono scene: exit 2 with the reason",
      rc == 2 and "--downmix stereo: downmix from mono to stereo: expected a target with at most" in err, err)
bad = os.path.join(scratch, "bad.json")
with open(bad, "w") as f:
    f.write('{"segue_scene": 1, "channels": 2, "layout": "5.1"}')
rc, out, err = run("render", bad, "-o", os.path.join(scratch, "x.wav"))
check("channels against layout: exit 3 naming /channels",
      rc == 3 and 'bad.json: /channels: expected 6 (the channels of /layout "5.1")' in err, err)

for failure in failures:
    print(failure)
print(f"{checks - len(failures)} of {checks} checks passed")
sys.exit(1 if failures else 0)
