include(Catch)
# Every discovered test runs with `--warn NoTests`: an entry whose name matches no test case (a name that
# CMake's list syntax mangles: ';', or an unbalanced '[') fails instead of passing with "No tests ran".
# One test binary per module; test files mirror the source tree (tests/core/...).
file(GLOB_RECURSE SEGUE_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(segue_core_tests ${SEGUE_CORE_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
target_include_directories(segue_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
  ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(segue_core_tests PRIVATE segue::core Catch2::Catch2WithMain PkgConfig::EBUR128)
target_compile_definitions(segue_core_tests PRIVATE
  SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
catch_discover_tests(segue_core_tests EXTRA_ARGS --warn NoTests PROPERTIES LABELS "unit")

# The other modules' tests, each in a binary of its own (tests/<module>/...).
foreach(module music plugins)
  file(GLOB_RECURSE module_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(module STREQUAL "music" AND NOT SEGUE_HAVE_RUBBERBAND)
    # Built without Rubber Band: the tests that pin its behaviour (and loop cues' stretched audio) are left
    # out; VarispeedStretchTests.cpp covers the stretcher that replaces it.
    list(FILTER module_tests EXCLUDE REGEX "/loops/(LoopStretch|RealtimeLoopStretcher|LoopCue)Tests\\.cpp$")
  endif()
  if(module_tests AND TARGET segue_${module})
    add_executable(segue_${module}_tests ${module_tests} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
    target_include_directories(segue_${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
      ${PROJECT_SOURCE_DIR}/${module}/src ${PROJECT_SOURCE_DIR}/core/src)
    target_link_libraries(segue_${module}_tests PRIVATE segue::${module} Catch2::Catch2WithMain)
    target_compile_definitions(segue_${module}_tests PRIVATE
      SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
    catch_discover_tests(segue_${module}_tests EXTRA_ARGS --warn NoTests PROPERTIES LABELS "unit;${module}")
  endif()
endforeach()
# The LV2 tests' own plug-in that uses the worker (tests/plugins/lv2/worker-probe.lv2): a bundle in the build
# tree, which tests/plugins/lv2/Lv2WorkerTests.cpp puts on LV2_PATH.
if(TARGET segue_plugins_tests)
  set(SEGUE_TEST_LV2_DIR ${CMAKE_CURRENT_BINARY_DIR}/lv2)
  set(probe_source ${CMAKE_CURRENT_SOURCE_DIR}/plugins/lv2/worker-probe.lv2)
  add_library(segue_test_lv2_worker_probe MODULE ${probe_source}/worker_probe.c)
  set_target_properties(segue_test_lv2_worker_probe PROPERTIES PREFIX "" OUTPUT_NAME "worker_probe"
    LIBRARY_OUTPUT_DIRECTORY ${SEGUE_TEST_LV2_DIR}/segue-worker-probe.lv2 C_VISIBILITY_PRESET hidden)
  target_link_options(segue_test_lv2_worker_probe PRIVATE LINKER:--no-undefined)
  foreach(ttl manifest.ttl worker_probe.ttl)
    configure_file(${probe_source}/${ttl} ${SEGUE_TEST_LV2_DIR}/segue-worker-probe.lv2/${ttl} COPYONLY)
  endforeach()
  add_dependencies(segue_plugins_tests segue_test_lv2_worker_probe)
  target_compile_definitions(segue_plugins_tests PRIVATE SEGUE_TEST_LV2_DIR="${SEGUE_TEST_LV2_DIR}")
endif()

# Real-time safety: this binary interposes malloc, free, pthread locks and read/write, so it is kept apart.
add_executable(segue_rt_tests ${CMAKE_CURRENT_SOURCE_DIR}/rt/RealtimeSafetyTests.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rt/Interpose.cpp ${CMAKE_CURRENT_SOURCE_DIR}/rt/PortAudioTests.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rt/BinauralRealtimeTests.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
target_include_directories(segue_rt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(segue_rt_tests PRIVATE segue::core Catch2::Catch2WithMain ${CMAKE_DL_LIBS})
# Every module in a real-time session (tests/rt/ModuleSessionTests.cpp).
if(TARGET segue_music AND TARGET segue_plugins)
  target_sources(segue_rt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/rt/ModuleSessionTests.cpp)
  target_link_libraries(segue_rt_tests PRIVATE segue::music segue::plugins)
endif()
target_compile_definitions(segue_rt_tests PRIVATE SEGUE_LONG_TESTS=$<BOOL:${SEGUE_LONG_TESTS}>
  SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
# PortAudio's default device is ALSA's file plugin over the null device, configured in a HOME of its own.
set(SEGUE_ALSA_HOME ${CMAKE_CURRENT_BINARY_DIR}/alsa-home)
file(MAKE_DIRECTORY ${SEGUE_ALSA_HOME})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/rt/asoundrc.in ${SEGUE_ALSA_HOME}/.asoundrc @ONLY)
catch_discover_tests(segue_rt_tests EXTRA_ARGS --warn NoTests PROPERTIES LABELS "rt" ENVIRONMENT "HOME=${SEGUE_ALSA_HOME}")

# Golden-audio tests: the bundled scenes against committed renders (tests/golden/expected/).
include(SegueGolden)
file(GLOB SEGUE_GOLDEN_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/scenes/*.json)
if(NOT SEGUE_HAVE_RUBBERBAND) # its golden is Rubber Band's stretch
  list(FILTER SEGUE_GOLDEN_SCENES EXCLUDE REGEX "/acid-loops\\.json$")
endif()
foreach(scene ${SEGUE_GOLDEN_SCENES})
  get_filename_component(name ${scene} NAME_WE)
  segue_add_golden_test(NAME ${name} SCENE ${scene}
    GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/${name}.flac BLOCK_SIZES 37)
endforeach()
# The demo's first 4 seconds at 24 kHz (the whole demo is rendered by tools/bootstrap.sh).
segue_add_golden_test(NAME demo SCENE ${PROJECT_SOURCE_DIR}/content/demo.json
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/demo.flac ARGS --seconds 4 --sample-rate 24000
  BLOCK_SIZES 37)
# The game-driven mix (game parameters, a snapshot, ducking), whole, at 24 kHz; and at block sizes 1, 64,
# 479 and 4096, bit-identical.
segue_add_golden_test(NAME mix SCENE ${PROJECT_SOURCE_DIR}/content/mix.json
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/mix.flac ARGS --sample-rate 24000
  BLOCK_SIZES 1 64 479 4096)
# The 3D demo (content/spatial.json: a fly-by with doppler, a circling emitter, occlusion, a cone) rendered
# binaurally (`--layout binaural`, MIT KEMAR), its first 6 seconds at 24 kHz, bit-identical at block sizes
# 1, 64, 479 and 4096; and its first 4 seconds over 5.1 speakers (VBAP, `--layout 5.1`).
segue_add_golden_test(NAME spatial-binaural SCENE ${PROJECT_SOURCE_DIR}/content/spatial.json
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/spatial-binaural.flac
  ARGS --seconds 6 --sample-rate 24000 --layout binaural BLOCK_SIZES 1 64 479 4096)
segue_add_golden_test(NAME spatial-surround51 SCENE ${PROJECT_SOURCE_DIR}/content/spatial.json
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/spatial-surround51.flac
  ARGS --seconds 4 --sample-rate 24000 --layout 5.1 BLOCK_SIZES 37)

# The command line: exit statuses and messages for good and bad input.
add_test(NAME cli.bad-input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:segue>
  ${CMAKE_CURRENT_BINARY_DIR}/cli-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.bad-input PROPERTIES LABELS "cli")
# The conventions of docs/cli.md: output formats, --json FILE|-, snake_case keys, messages, exit statuses,
# unknown commands, quiet audio back ends, play --null, plugin list widths.
add_test(NAME cli.conventions COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/conventions_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/cli-conventions-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.conventions PROPERTIES LABELS "cli")
# `segue render --log FILE.jsonl`: the event log against the summary, and at two block sizes.
add_test(NAME cli.render-log COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/render_log_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/cli-render-log-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.render-log PROPERTIES LABELS "cli")
# `segue render` of a 5.1 scene: the channel mask, --downmix stereo and mono against ITU-R BS.775, refusals.
add_test(NAME cli.render-layout COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/render_layout_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/cli-render-layout-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.render-layout PROPERTIES LABELS "cli")
# `segue render --timeline` and `segue music report --timeline`: the pictures against the event log.
add_test(NAME cli.render-timeline COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/render_timeline_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/cli-render-timeline-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.render-timeline PROPERTIES LABELS "cli")
# `segue monitor --null` loaded by headless Chromium (skipped, 77, without chromium or the monitor).
add_test(NAME cli.monitor-browser COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/monitor_browser_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/cli-monitor-browser-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.monitor-browser PROPERTIES LABELS "browser;cli" SKIP_RETURN_CODE 77 TIMEOUT 300)

# Numerical stress (label "stress"): a short form here; -DSEGUE_LONG_TESTS=ON for 10 minutes per pattern.
file(GLOB SEGUE_STRESS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stress/*.cpp)
add_executable(segue_stress_tests ${SEGUE_STRESS_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
target_include_directories(segue_stress_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(segue_stress_tests PRIVATE segue::core Catch2::Catch2WithMain)
target_compile_definitions(segue_stress_tests PRIVATE SEGUE_LONG_TESTS=$<BOOL:${SEGUE_LONG_TESTS}>
  SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The heap soak reads glibc's in-use figure, which counts the chunks a thread's tcache keeps for reuse as
# in use; with the tcache off the figure is exact, so a leak of a few bytes a cycle shows.
catch_discover_tests(segue_stress_tests EXTRA_ARGS --warn NoTests PROPERTIES LABELS "stress" ENVIRONMENT "GLIBC_TUNABLES=glibc.malloc.tcache_count=0")

# Fuzz targets (tests/fuzz/Fuzz<Name>.cpp). In the normal build each replays its committed corpus
# (tests/fuzz/corpus/<target>/, ctest fuzz.replay.*) and runs a short seeded mutation session
# (fuzz.mutate.*, SEGUE_FUZZ_MUTATIONS inputs); configured with clang and -DSEGUE_FUZZ=ON they are
# libFuzzer binaries for long sessions (docs/reliability.md).
set(SEGUE_FUZZ_MUTATIONS 3000 CACHE STRING "Inputs per target in the ctest mutation session")
set(segue_fuzz_targets scene:FuzzScene:segue_core audio:FuzzAudioFile:segue_core)
if(TARGET segue_music)
  list(APPEND segue_fuzz_targets acid:FuzzAcidChunk:segue_music script:FuzzEventScript:segue_music
    bank-state:FuzzBankState:segue_music midi:FuzzMidiFile:segue_music
    scene-banks:FuzzSceneBanks:segue_music scene-music:FuzzSceneMusic:segue_music)
endif()
if(TARGET segue_capi)
  list(APPEND segue_fuzz_targets capi:FuzzCApi:segue_capi)
endif()
if(TARGET segue_plugins)
  list(APPEND segue_fuzz_targets plugin-state:FuzzPluginState:segue_plugins
    plugin-host:FuzzPluginHost:segue_plugins)
endif()
foreach(entry ${segue_fuzz_targets})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 target)
  list(GET parts 1 source)
  list(GET parts 2 library)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${source}.cpp)
  if(SEGUE_FUZZ)
    add_executable(segue_fuzz_${target} ${source})
    target_link_options(segue_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(segue_fuzz_${target} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/ReplayMain.cpp)
    add_test(NAME fuzz.mutate.${target} COMMAND segue_fuzz_${target} --mutate ${SEGUE_FUZZ_MUTATIONS} --seed 1
      ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz.mutate.${target} PROPERTIES LABELS "fuzz")
  endif()
  target_link_libraries(segue_fuzz_${target} PRIVATE ${library})
  target_compile_definitions(segue_fuzz_${target} PRIVATE SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # libFuzzer given a folder fuzzes forever; -runs=0 only replays it.
  set(replay_flags)
  if(SEGUE_FUZZ)
    set(replay_flags -runs=0)
  endif()
  add_test(NAME fuzz.replay.${target}
    COMMAND segue_fuzz_${target} ${replay_flags} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  set_tests_properties(fuzz.replay.${target} PROPERTIES LABELS "fuzz")
endforeach()

# Test plug-ins that misbehave on purpose, for tests/plugins (MODULE libraries built against the SDK only).
add_subdirectory(fixtures/plugins)

# Names and paths in any script: the bundled scene in tests/fixtures/scènes du monde 世界 🎵/ rendered, its
# summary, JSON, log and messages checked for every name; a test plug-in in a folder named in any script
# (label "cli").
add_test(NAME cli.names-in-any-script COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/names_in_any_script_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/cli-names-scratch ${PROJECT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/fixtures/plugins)
set_tests_properties(cli.names-in-any-script PROPERTIES LABELS "cli")
# `segue plugin validate` exit statuses for a good built-in and for the test plug-ins.
add_test(NAME cli.plugin-validate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plugin_validate_test.sh $<TARGET_FILE:segue>
  ${PROJECT_BINARY_DIR}/lib/segue/plugins ${CMAKE_CURRENT_BINARY_DIR}/fixtures/plugins)
set_tests_properties(cli.plugin-validate PROPERTIES LABELS "cli")

# The C API (capi/): a C99 program that includes segue.h and links libsegue.so, the shared library's
# exports against the header, and the C API against the C++ API it wraps (label "capi").
if(TARGET segue_capi)
  add_executable(segue_capi_c_test ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiCTest.c)
  set_target_properties(segue_capi_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(segue_capi_c_test PRIVATE -pedantic-errors -Werror)
  target_link_libraries(segue_capi_c_test PRIVATE segue::segue_shared m)
  add_test(NAME capi.c99 COMMAND segue_capi_c_test ${PROJECT_SOURCE_DIR})
  add_test(NAME capi.exports COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/capi/check_exports.py
    $<TARGET_FILE:segue_capi_shared> ${PROJECT_SOURCE_DIR}/capi/include/segue/segue.h)
  # docs/api.md is generated from segue.h and up to date; every function carries a thread annotation.
  add_test(NAME capi.api-doc COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/gen-api-doc.py
    ${PROJECT_SOURCE_DIR}/capi/include/segue/segue.h --check ${PROJECT_SOURCE_DIR}/docs/api.md)
  set_tests_properties(capi.c99 capi.exports capi.api-doc PROPERTIES LABELS "capi")
  add_executable(segue_capi_tests ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiBusesTests.cpp ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiVoicesTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiSpatialTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiParametersTests.cpp ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiVoiceParametersTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiSessionTests.cpp ${CMAKE_CURRENT_SOURCE_DIR}/capi/GameSessionSoakTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/capi/CApiProfileTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
  # capi/src: the voice parameter soak reads the scene timeline's bookkeeping (CApiEngine.h).
  target_include_directories(segue_capi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
    ${PROJECT_SOURCE_DIR}/capi/src)
  target_link_libraries(segue_capi_tests PRIVATE segue::segue Catch2::Catch2WithMain)
  target_compile_definitions(segue_capi_tests PRIVATE SEGUE_LONG_TESTS=$<BOOL:${SEGUE_LONG_TESTS}>
    SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(segue_capi_tests EXTRA_ARGS --warn NoTests PROPERTIES LABELS "unit;capi")
endif()
# The CLI's pictures (tools/segue/commands/DiffPicture.cpp, TimelinePicture.cpp), read back through libpng
# (label "cli").
if(TARGET segue_cli_pictures)
  add_executable(segue_tools_tests ${CMAKE_CURRENT_SOURCE_DIR}/tools/segue/commands/DiffPictureTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/tools/segue/commands/TimelinePictureTests.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
  target_include_directories(segue_tools_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(segue_tools_tests PRIVATE segue_cli_pictures Catch2::Catch2WithMain)
  target_compile_definitions(segue_tools_tests PRIVATE
    SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(segue_tools_tests EXTRA_ARGS --warn NoTests PROPERTIES LABELS "unit;cli")
endif()
# `segue compare --diff-wav/--diff-png` on a failing comparison: a valid PNG and a WAV of the right length.
add_test(NAME cli.compare-diff COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/compare_diff_test.py
  $<TARGET_FILE:segue> ${CMAKE_CURRENT_BINARY_DIR}/compare-diff-scratch)
set_tests_properties(cli.compare-diff PROPERTIES LABELS "cli")

# Every `segue bench` in a quick form checks its own workload (voices really mixed, output at the expected
# level, plug-ins really processed, the stretcher really ran) and fails loudly otherwise; these tests assert
# those checks, never times (label "bench"). bench.mixer-virtual reproduces the workload that measured
# nothing (4096 voices under the -80 dB virtual threshold) and expects the checks to catch it.
function(segue_add_bench_test name min_checks status pattern)
  add_test(NAME bench.${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_test.sh $<TARGET_FILE:segue>
    ${min_checks} ${status} "${pattern}" -- bench ${ARGN})
  set_tests_properties(bench.${name} PROPERTIES LABELS "bench" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()
segue_add_bench_test(mixer 13 0 "all [0-9]+ checks passed"
  mixer --quick --voices 1 64 4096 --no-openal)
segue_add_bench_test(mixer-virtual 0 3 "4096 voices: real voices mixed = 0"
  mixer --quick --voices 4096 --no-openal --virtual-threshold-db -80)
segue_add_bench_test(skip 12 0 "all [0-9]+ checks passed" skip --quick)
segue_add_bench_test(plugins 15 0 "all [0-9]+ checks passed" plugins --quick)
segue_add_bench_test(stretch 6 0 "all [0-9]+ checks passed" stretch --quick --quality short)
segue_add_bench_test(parameters 7 0 "all [0-9]+ checks passed" parameters --quick)
segue_add_bench_test(banks 7 0 "all checks passed" banks --quick)
segue_add_bench_test(music 4 0 "all checks passed" music --quick)
segue_add_bench_test(lv2 5 0 "all [0-9]+ checks passed" lv2 --blocks 100)
# 22 checks of Segue's own work (more with OpenAL Soft beside it: its sources playing, its HRTF on).
segue_add_bench_test(binaural 22 0 "all [0-9]+ checks passed" binaural --quick)
# 3D panning (stereo, 7.1) against 2D voices, OpenAL Soft's panning, the double-precision model; then the
# binaural bench's checks. 82 checks of Segue's own work (more with OpenAL Soft beside it).
segue_add_bench_test(spatial 82 0 "all [0-9]+ checks passed" spatial --quick)

# Every test name is one ctest entry (no '[', ']' or ';', which CMake lists would misread).
set(segue_test_binaries $<TARGET_FILE:segue_core_tests> $<TARGET_FILE:segue_rt_tests>)
foreach(module music plugins capi)
  if(TARGET segue_${module}_tests)
    list(APPEND segue_test_binaries $<TARGET_FILE:segue_${module}_tests>)
  endif()
endforeach()
add_test(NAME tests.names COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/check_test_names.sh ${segue_test_binaries})
set_tests_properties(tests.names PROPERTIES LABELS "unit")
