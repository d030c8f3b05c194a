#!/usr/bin/env bash
# Sets up a fresh Debian machine for Segue: installs the Debian packages that are missing, builds the
# release preset, and renders the bundled interactive score to build/score.wav (and the mix and
# slot-machine demos to build/demo.wav and build/slots.wav), each with a summary.
#
#   tools/bootstrap.sh            install (as root, or through sudo), build, render the demo
#   SEGUE_PRESET=debug tools/bootstrap.sh
set -euo pipefail
cd "$(dirname "$0")/.."

preset="${SEGUE_PRESET:-release}"
packages=(
  build-essential cmake pkg-config
  libsndfile1-dev portaudio19-dev librubberband-dev libebur128-dev
  nlohmann-json3-dev libcli11-dev catch2
  liblilv-dev lv2-dev            # LV2 hosting
  mda-lv2 swh-lv2                # LV2 plug-ins for the LV2 tests and the golden LV2 scene
  libasound2-plugins alsa-utils
  libasound2-dev libjack-jackd2-dev  # the CLI quiets ALSA's and JACK's messages (segue devices/play)
  libpng-dev libfreetype-dev fonts-dejavu-core libkissfft-dev  # segue compare --diff-png: PNG, labels, FFT
  libmp3lame-dev                 # pkg-config --static segue: libsndfile's sndfile.pc lists -lmp3lame
  libmysofa-dev                  # SOFA HRTF data sets for binaural output (libmysofa1: MIT KEMAR set)
  libopenal-dev   # optional: OpenAL Soft as the reference point of `segue bench mixer`
  clang libclang-rt-14-dev  # tools/ci/fuzz.sh: libFuzzer (-fsanitize=fuzzer) with ASan and UBSan
  libcpp-httplib-dev             # segue monitor: its page over HTTP on 127.0.0.1 (optional)
  chromium                       # the browser test of segue monitor (ctest label browser): about 120 MB
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bootstrap: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake --preset "$preset"
cmake --build --preset "$preset"

segue="build/$preset/tools/segue"
# The main job: the interactive score played through a 3-minute gameplay session (explore, tension,
# battle, bridges, stingers), then the mix demo, the slot-machine banks and the acid loops.
"$segue" render content/score.json --events content/score-session.json -o build/score.wav
echo
"$segue" render content/demo.json -o build/demo.wav
echo
"$segue" render content/slots.json -o build/slots.wav
echo
"$segue" render content/loops.json -o build/loops.wav
