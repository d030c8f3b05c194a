#!/usr/bin/env bash
# Installs Segue into a temporary prefix and builds the examples against that prefix only, the way a game
# team and a plug-in developer would:
#
#   1. cmake --install BUILD --prefix PREFIX (headers, static and shared libraries, the CLI, the plug-in
#      SDK, the CMake packages Segue and SeguePluginSdk, segue.pc and segue-plugin-sdk.pc)
#   2. examples/game-loop: configure with find_package(Segue) from PREFIX, build, run offline, and check
#      its output with the golden kit of the installed package (ctest: expected/*.flac)
#   3. the same program compiled by hand with pkg-config segue, and linked statically (libsegue.a only,
#      pkg-config --static) with no libsegue.so in sight
#   4. the installed copy of the example (share/segue/examples/game-loop) copied anywhere: configured with
#      find_package(Segue) while pkg-config finds none of the static libraries' -dev packages (the
#      shared library does not need them), built, run and checked against its goldens
#   5. plugins/examples: configure with find_package(SeguePluginSdk) from PREFIX, build, and run
#      `segue plugin validate` (the installed CLI) on the plug-in
#
#   tools/ci/install-and-examples.sh [BUILD_DIR]     (default: build/release)
#
# Exit status 0 when every step passed. Set KEEP=1 to keep the temporary folder, UPDATE_GOLDENS=1 to
# rewrite examples/game-loop/expected/*.flac from this build instead of comparing (then review and commit).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$root/build/release}
work=$(mktemp -d "${TMPDIR:-/tmp}/segue-install.XXXXXX")
prefix=$work/prefix
if [[ "${KEEP:-0}" != 1 ]]; then trap 'rm -rf "$work"' EXIT; else echo "keeping $work"; fi
step() { printf '\n== %s\n' "$*"; }

step "install $build into $prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/segue/segue.h include/segue/core/Engine.h include/segue_plugin/segue_plugin.h \
         lib/libsegue.a lib/libsegue.so bin/segue lib/cmake/Segue/SegueConfig.cmake \
         lib/cmake/Segue/SegueGolden.cmake lib/cmake/SeguePluginSdk/SeguePluginSdkConfig.cmake \
         lib/pkgconfig/segue.pc lib/pkgconfig/segue-plugin-sdk.pc share/segue/content/demo.json \
         share/segue/content/score/explore-pad-1.flac share/segue/examples/game-loop/CMakeLists.txt \
         share/segue/examples/game-loop/game.json share/segue/examples/game-loop/expected/game-loop.flac; do
  [[ -e "$prefix/$f" ]] || { echo "missing in the prefix: $f"; exit 1; }
done
echo "installed $(grep -c -e Installing -e Up-to-date "$work/install.log") files"

# Only the prefix: no package registry, no build tree.
only_prefix=(-DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
             -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=Release)

step "examples/game-loop against the prefix"
cmake -S "$root/examples/game-loop" -B "$work/game-loop" "${only_prefix[@]}" \
  -DSEGUE_UPDATE_GOLDENS="$([[ "${UPDATE_GOLDENS:-0}" == 1 ]] && echo ON || echo OFF)" > "$work/game-loop-configure.log"
cmake --build "$work/game-loop" -j2
"$work/game-loop/game-loop" --seconds 12 --sample-rate 22050 "$work/game-loop.wav"
step "golden kit of the installed package"
ctest --test-dir "$work/game-loop" --output-on-failure

step "the game loop compiled with pkg-config segue"
PKG_CONFIG_PATH="$prefix/lib/pkgconfig" cc -std=c99 -Wall -Wextra -pedantic-errors \
  -DGAME_LOOP_DEFAULT_SCENE="\"$root/examples/game-loop/game.json\"" "$root/examples/game-loop/main.c" \
  $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs segue) -Wl,-rpath,"$prefix/lib" \
  -o "$work/game-loop-pc"
"$work/game-loop-pc" --seconds 2 --sample-rate 22050 "$work/game-loop-pc.wav" > /dev/null

step "the game loop linked statically: pkg-config --static segue, libsegue.a only"
static_prefix=$work/static-prefix
cp -a "$prefix" "$static_prefix"
rm -f "$static_prefix"/lib/libsegue.so*
PKG_CONFIG_PATH="$static_prefix/lib/pkgconfig" cc -std=c99 -Wall -Wextra -pedantic-errors \
  -DGAME_LOOP_DEFAULT_SCENE="\"$root/examples/game-loop/game.json\"" "$root/examples/game-loop/main.c" \
  $(PKG_CONFIG_PATH="$static_prefix/lib/pkgconfig" pkg-config --static --cflags --libs segue) -o "$work/game-loop-static"
if ldd "$work/game-loop-static" | grep -q libsegue; then echo "game-loop-static links libsegue.so"; exit 1; fi
"$work/game-loop-static" --seconds 2 --sample-rate 22050 "$work/game-loop-static.wav" > /dev/null
"$prefix/bin/segue" compare "$work/game-loop-pc.wav" "$work/game-loop-static.wav"

step "the installed example, copied anywhere, without the static libraries' -dev packages"
cp -a "$prefix/share/segue/examples/game-loop" "$work/game-loop-copy"
mkdir -p "$work/no-pkgconfig"
PKG_CONFIG_LIBDIR="$work/no-pkgconfig" PKG_CONFIG_PATH="" cmake -S "$work/game-loop-copy" \
  -B "$work/game-loop-copy-build" "${only_prefix[@]}" > "$work/game-loop-copy-configure.log"
grep -q "only Segue::segue_shared and Segue::cli are usable" "$work/game-loop-copy-configure.log" \
  || { echo "find_package(Segue) did not report the missing -dev packages"; cat "$work/game-loop-copy-configure.log"; exit 1; }
cmake --build "$work/game-loop-copy-build" -j2
(cd /tmp && "$work/game-loop-copy-build/game-loop" --seconds 2 --sample-rate 22050 "$work/game-loop-copy.wav" > /dev/null)
ctest --test-dir "$work/game-loop-copy-build" --output-on-failure

step "plugins/examples against the prefix"
cmake -S "$root/plugins/examples" -B "$work/plugin" "${only_prefix[@]}" > "$work/plugin-configure.log"
cmake --build "$work/plugin" -j2
"$prefix/bin/segue" plugin validate "$work/plugin/example-tremolo.so"

step "install and examples: OK"
