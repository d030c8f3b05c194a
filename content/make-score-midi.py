#!/usr/bin/env python3
"""Writes content/score/explore-bells.mid: the MIDI clip of the demo MIDI cue (docs/scene-format.md,
"MIDI cues and stems"), played by the built-in synth (org.segue.synth).

A Standard MIDI File written byte by byte (python3, standard library only): format 1, 480 ticks per
quarter note, track 0 holds the tempo (120 bpm) and the meter (4/4), track 1 a 2-bar A minor figure
on channel 1 with running status and a filter-cutoff (CC 74) swell. Running it again writes an
identical file.
"""
import os
import struct

PPQ = 480


def vlq(value):
    out = [value & 0x7F]
    value >>= 7
    while value:
        out.append(0x80 | (value & 0x7F))
        value >>= 7
    return bytes(reversed(out))


def chunk(kind, body):
    return kind + struct.pack(">I", len(body)) + body


def track(events):
    """events: (tick, bytes) in any order; written sorted (stable), with running status."""
    body = bytearray()
    last_tick = 0
    running = None
    for tick, data in sorted(events, key=lambda e: e[0]):
        body += vlq(tick - last_tick)
        last_tick = tick
        status = data[0]
        if status < 0xF0 and status == running:
            body += data[1:]
        else:
            body += data
            running = status if status < 0xF0 else None
    return chunk(b"MTrk", bytes(body))


def main():
    tempo = [(0, bytes([0xFF, 0x51, 0x03]) + (500000).to_bytes(3, "big")),
             (0, bytes([0xFF, 0x58, 0x04, 4, 2, 24, 8])),
             (8 * PPQ, bytes([0xFF, 0x2F, 0x00]))]
    # A minor: A4 C5 E5 G5 B5 over two bars, eighth notes with a held note at each bar's end.
    figure = [(0.0, 69, 0.45, 96), (0.5, 72, 0.45, 80), (1.0, 76, 0.45, 88), (1.5, 79, 0.45, 76),
              (2.0, 83, 0.9, 92), (3.0, 79, 0.45, 72), (3.5, 76, 0.45, 70),
              (4.0, 72, 0.45, 90), (4.5, 76, 0.45, 78), (5.0, 79, 0.45, 86), (5.5, 81, 0.45, 74),
              (6.0, 84, 1.8, 94)]
    notes = []
    for beat, key, length, velocity in figure:
        on = int(round(beat * PPQ))
        notes.append((on, bytes([0x90, key, velocity])))
        notes.append((on + int(round(length * PPQ)), bytes([0x90, key, 0])))  # velocity 0 = note off
    for step in range(9):  # CC 74 swell: 40 -> 104 over the two bars
        notes.append((step * PPQ, bytes([0xB0, 74, 40 + 8 * step])))
    notes.append((8 * PPQ, bytes([0xFF, 0x2F, 0x00])))
    data = chunk(b"MThd", struct.pack(">HHH", 1, 2, PPQ)) + track(tempo) + track(notes)
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, "score", "explore-bells.mid")
    with open(path, "wb") as f:
        f.write(data)
    print(f"{path}: {len(data)} bytes, {len(figure)} notes")


if __name__ == "__main__":
    main()
