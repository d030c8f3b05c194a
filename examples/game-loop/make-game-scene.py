#!/usr/bin/env python3
"""Writes game.json: the music of content/score.json and the sound-effect banks of content/slots.json in
one scene, for the game-loop example (python3, standard library only). From this folder:

    python3 make-game-scene.py

The score is taken whole (sounds, buses, "music"). From the slot machine come the sounds the banks use,
the buses they play on (sfx with reels, coins, wins; room and ambience) and the "banks" section without
its own trigger list: in the example the game loop fires the banks. Paths point into ../../content.
"""
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
content = os.path.join(here, "..", "..", "content")
score = json.load(open(os.path.join(content, "score.json")))
slots = json.load(open(os.path.join(content, "slots.json")))

scene = {k: score[k] for k in ("segue_scene", "sample_rate", "channels", "seed", "interpolation")}
scene["duration_s"] = 20.0
banks = slots["banks"]


def relocated(sound):
    sound = dict(sound)
    sound["file"] = "../../content/" + sound["file"]
    return sound


scene["sounds"] = [relocated(s) for s in score["sounds"]]
known = {s["id"] for s in scene["sounds"]}
scene["sounds"] += [relocated(s) for s in slots["sounds"] if s["id"] not in known and s["id"] != "pad"]
taken = {b["id"] for b in score["buses"]}
scene["buses"] = score["buses"] + [b for b in slots["buses"] if b["id"] not in taken]
scene["master"] = score["master"]
scene["music"] = score["music"]
scene["banks"] = {k: v for k, v in banks.items() if k not in ("events", "duration_s")}

with open(os.path.join(here, "game.json"), "w") as f:
    json.dump(scene, f, indent=1)
    f.write("\n")
print("wrote game.json:", len(scene["sounds"]), "sounds,", len(scene["buses"]), "buses,",
      len(scene["banks"]["banks"]), "banks")
