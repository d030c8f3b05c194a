#!/usr/bin/env python3
"""`segue compare --diff-wav --diff-png`: a failing comparison writes a valid PNG and a WAV of the right
length; a passing one writes neither.

    compare_diff_test.py <segue> <scratch dir>

The inputs are made here (python's wave module): A is 1000 frames of a 16-bit stereo sine at 48 kHz, B the
same plus 200 frames and a click at frame 500. The PNG is checked with an independent decoder (zlib): its
signature, the IHDR size and format, every chunk's CRC, the length of the decompressed scanlines and that it
is compressed. Its pixels are checked by tests/tools/segue/commands/DiffPictureTests.cpp (read back through
libpng).
"""
import math
import os
import struct
import subprocess
import sys
import wave
import zlib

segue, scratch = sys.argv[1], sys.argv[2]
os.makedirs(scratch, exist_ok=True)
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL:", what)


def write_wav(path, frames, click_at=None):
    with wave.open(path, "wb") as w:
        w.setnchannels(2)
        w.setsampwidth(2)
        w.setframerate(48000)
        data = bytearray()
        for i in range(frames):
            x = int(round(8000 * math.sin(2 * math.pi * 440 * i / 48000)))
            if click_at is not None and i == click_at:
                x = 30000
            data += struct.pack("<hh", x, x)
        w.writeframes(bytes(data))


a = os.path.join(scratch, "a.wav")
b = os.path.join(scratch, "b.wav")
diff_wav = os.path.join(scratch, "diff.wav")
diff_png = os.path.join(scratch, "diff.png")
write_wav(a, 1000)
write_wav(b, 1200, click_at=500)
for path in (diff_wav, diff_png):
    if os.path.exists(path):
        os.remove(path)

# Identical files: exit 0, nothing written.
rc = subprocess.run([segue, "compare", a, a, "--diff-wav", diff_wav, "--diff-png", diff_png],
                    stdout=subprocess.DEVNULL).returncode
check(rc == 0, f"identical files: exit 0 (got {rc})")
check(not os.path.exists(diff_wav) and not os.path.exists(diff_png), "identical files: no difference files")

# Different files: exit 1, both written.
rc = subprocess.run([segue, "compare", a, b, "--max-abs", "1e-4", "--diff-wav", diff_wav, "--diff-png", diff_png],
                    stdout=subprocess.DEVNULL).returncode
check(rc == 1, f"different files: exit 1 (got {rc})")

# The WAV: 1200 frames (the longer file), 2 channels, 48 kHz, 32-bit float (format 3, 8 bytes a frame).
with open(diff_wav, "rb") as f:
    riff = f.read()
check(riff[:4] == b"RIFF" and riff[8:12] == b"WAVE", "diff WAV: RIFF/WAVE header")
pos, fmt, data = 12, None, None
while pos + 8 <= len(riff):
    cid, size = riff[pos:pos + 4], struct.unpack("<I", riff[pos + 4:pos + 8])[0]
    body = riff[pos + 8:pos + 8 + size]
    if cid == b"fmt ":
        fmt = struct.unpack("<HHIIHH", body[:16])
    elif cid == b"data":
        data = body
    pos += 8 + size + (size & 1)
check(fmt is not None and fmt[1] == 2 and fmt[2] == 48000 and fmt[5] == 32, f"diff WAV: 2 ch 48 kHz 32-bit ({fmt})")
check(fmt is not None and fmt[0] in (3, 0xFFFE), f"diff WAV: float format ({fmt})")
check(data is not None and len(data) == 1200 * 8, f"diff WAV: 1200 frames (got {len(data) // 8 if data else None})")
if data is not None and len(data) == 1200 * 8:
    samples = struct.unpack("<2400f", data)
    click = samples[500 * 2]
    expected = (30000 - round(8000 * math.sin(2 * math.pi * 440 * 500 / 48000))) / 32768.0
    check(abs(click - expected) < 1e-6, f"diff WAV: B - A at the click is {expected:.6f} (got {click:.6f})")
    nonzero = [i for i in range(2000) if samples[i] != 0.0]
    check(nonzero == [1000, 1001], f"diff WAV: over A's length only the click differs (got {nonzero[:8]})")
    tail = samples[1000 * 2]
    check(abs(tail - round(8000 * math.sin(2 * math.pi * 440 * 1000 / 48000)) / 32768.0) < 1e-6,
          "diff WAV: past A's end the difference is B itself")

# The PNG.
with open(diff_png, "rb") as f:
    png = f.read()
check(png[:8] == b"\x89PNG\r\n\x1a\n", "diff PNG: signature")
pos, chunks = 8, []
while pos + 12 <= len(png):
    length = struct.unpack(">I", png[pos:pos + 4])[0]
    ctype = png[pos + 4:pos + 8]
    body = png[pos + 8:pos + 8 + length]
    crc = struct.unpack(">I", png[pos + 8 + length:pos + 12 + length])[0]
    check(zlib.crc32(ctype + body) & 0xFFFFFFFF == crc, f"diff PNG: CRC of {ctype!r}")
    chunks.append((ctype, body))
    pos += 12 + length
check(pos == len(png), "diff PNG: chunks fill the file exactly")
names = [c for c, _ in chunks]
check(names[0] == b"IHDR" and names[-1] == b"IEND" and b"IDAT" in names, f"diff PNG: chunks {names}")
width, height, depth, colour, comp, filt, interlace = struct.unpack(">IIBBBBB", chunks[0][1])
# DiffPictureLayout for 2 channels: header 46, waveform 18 + 80, two level bands of 18 + 121, three
# spectrograms of 18 + 128, time axis 28.
check((width, height) == (1000, 46 + 98 + 2 * 139 + 3 * 146 + 28), f"diff PNG: IHDR 1000 x 888 (got {width} x {height})")
check((depth, colour, comp, filt, interlace) == (8, 2, 0, 0, 0), "diff PNG: 8-bit RGB, no interlace")
raw = zlib.decompress(b"".join(body for c, body in chunks if c == b"IDAT"))
check(len(raw) == height * (1 + 3 * width), f"diff PNG: {height} scanlines of {1 + 3 * width} bytes (got {len(raw)})")
check(all(raw[y * (1 + 3 * width)] <= 4 for y in range(height)), "diff PNG: a PNG filter byte on every row")
check(len(png) < height * width * 3 // 4, f"diff PNG: compressed ({len(png)} bytes)")

sys.exit(1 if failures else 0)
