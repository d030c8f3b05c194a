#!/usr/bin/env bash
# The segue command line on good and bad input: exit statuses (0 ok, 1 check failed, 2 usage, 3 runtime
# error: docs/cli.md) and messages that name the file and the place in it.
# Usage: bad_input_test.sh SEGUE SCRATCH SOURCE_DIR
set -u
segue="$1"; scratch="$2"; src="$3"
rm -rf "$scratch"; mkdir -p "$scratch"; cd "$scratch"
failures=0; checks=0

# expect STATUS PATTERN -- command...: the exit status must be STATUS and stderr+stdout must match PATTERN.
expect() {
  local want="$1" pattern="$2"; shift 3
  local out status
  out=$("$@" 2>&1); status=$?
  checks=$((checks + 1))
  if [ "$status" -ne "$want" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    failures=$((failures + 1))
    printf 'FAIL: %s\n  wanted exit %s and /%s/, got exit %s:\n%s\n' "$*" "$want" "$pattern" "$status" "$out"
  fi
}

sounds="$src/content/sounds"
printf '{"segue_scene": 1, "sounds": [ {"id": "k", "file": "%s/kick.wav"} ],\n "events": [ {"time_s": 0, "play": "k", "gain_db": "loud"} ]}\n' "$sounds" > wrong-type.json
printf '{"segue_scene": 1,\n  "sounds": [ \n' > truncated.json
printf '{"segue_scene": 1, "sounds": [ {"id": "k", "file": "nowhere.wav"} ], "events": []}\n' > missing-sound.json
printf '{"segue_scene": 1, "sounds": [ {"id": "k", "file": "noise.wav"} ], "events": []}\n' > non-audio.json
head -c 3000 /dev/urandom > noise.wav
printf '{"segue_scene": 7, "events": []}\n' > version.json
printf '{"segue_scene": 1, "events": [ {"time_s": 0, "play": "ghost"} ]}\n' > unknown-sound.json
printf '{"segue_scene": 1, "duration_s": 0.5, "sounds": [ {"id": "k", "file": "%s/kick.wav"} ], "events": [ {"time_s": 0.1, "play": "k"} ]}\n' "$sounds" > ok.json

expect 3 "wrong-type.json.*/events/0/gain_db.*number.*string"  -- "$segue" render wrong-type.json -o out.wav
expect 3 "truncated.json:[0-9]+:[0-9]+"                         -- "$segue" render truncated.json -o out.wav
expect 3 "missing-sound.json.*/sounds/0/file.*nowhere.wav"      -- "$segue" render missing-sound.json -o out.wav
expect 3 "non-audio.json.*/sounds/0/file.*noise.wav"            -- "$segue" render non-audio.json -o out.wav
expect 3 "version.json.*/segue_scene.*7"                        -- "$segue" render version.json -o out.wav
expect 3 "unknown-sound.json.*/events/0/play.*ghost"            -- "$segue" render unknown-sound.json -o out.wav
expect 3 "no-such-scene.json"                                   -- "$segue" render no-such-scene.json -o out.wav
expect 2 "block-size"                                           -- "$segue" render ok.json -o out.wav --block-size 0
expect 2 "bits"                                                 -- "$segue" render ok.json -o out.wav --bits 12
[ -e out.wav ] && { echo "FAIL: a failed render left out.wav behind"; failures=$((failures + 1)); }

expect 0 "duration +0.500 s \(24000 frames\)"                   -- "$segue" render ok.json -o ok.wav
expect 0 "duration +0.500 s \(24000 frames\)"                   -- "$segue" render ok.json -o ok-b1.wav --block-size 1
expect 0 "identical|max abs +0"                                 -- "$segue" compare ok.wav ok-b1.wav
expect 0 "24000"                                                -- "$segue" info ok.wav
expect 0 "\"frames\": *24000"                                   -- "$segue" info --json - ok.wav
expect 3 "noise.wav"                                            -- "$segue" info noise.wav
expect 3 "absent.wav"                                           -- "$segue" info absent.wav
expect 0 "duration +0.250 s"                                    -- "$segue" render ok.json -o short.wav --seconds 0.25
expect 1 "length"                                               -- "$segue" compare ok.wav short.wav
expect 0 "rendered"                                             -- "$segue" render ok.json -o loud.wav --seed 99
expect 1 "snr +[0-9]"                                                -- "$segue" compare ok.wav loud.wav
expect 3 "absent.wav"                                           -- "$segue" compare ok.wav absent.wav
expect 0 "peak +-[0-9]+\.[0-9]+ dBFS"                  -- "$segue" render ok.json -o ok.flac --bits 24

echo "$((checks - failures)) passed, $failures failed"
[ "$failures" -eq 0 ]
