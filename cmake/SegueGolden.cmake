# segue_add_golden_test(NAME <name> SCENE <scene.json> GOLDEN <golden.flac>
#                       [MAX_ABS <x>] [MIN_SNR_DB <y>] [ARGS <render args>...] [BLOCK_SIZES <n>...])
# segue_add_golden_test(NAME <name> COMMAND <program> [<args>...] GOLDEN <golden.flac> [MAX_ABS ...])
#
# Adds a ctest that renders SCENE with `segue render` (24-bit FLAC) and compares it with GOLDEN using
# `segue compare`: the test passes when the largest sample difference is at most MAX_ABS (default 2e-5,
# about -94 dBFS) and the SNR is at least MIN_SNR_DB (default 90 dB). Configure with
# -DSEGUE_UPDATE_GOLDENS=ON to rewrite the goldens from the current engine instead of comparing.
#
# BLOCK_SIZES renders SCENE again at each of these block sizes (`--block-size`) and requires every
# render to be bit-identical with the first: the engine's output must not depend on how frames are split
# into blocks, and a plug-in that sleeps or resets at a block boundary shows here.
#
# With COMMAND instead of SCENE the render is your own program's (a game's offline render through the C
# API, say): the test runs `<program> <args>... <output.flac>`, which must write that file, then compares.
#
# On a failed comparison the test also writes, next to its output (golden-out/<name>.flac):
#   <name>.diff.wav  the difference (output - golden), 32-bit float
#   <name>.diff.png  the golden and the output, |output - golden| in dBFS per channel with the tolerance
#                    line and the worst frame, spectrograms (docs/cli.md)
#
# Works in Segue's own build (the `segue` target) and from the installed package (find_package(Segue):
# the imported Segue::cli). Set SEGUE_EXECUTABLE to use another `segue` program.
option(SEGUE_UPDATE_GOLDENS "Golden-audio tests rewrite their goldens instead of comparing" OFF)
set(SEGUE_GOLDEN_RUNNER ${CMAKE_CURRENT_LIST_DIR}/SegueGoldenRun.cmake)

function(segue_add_golden_test)
  cmake_parse_arguments(G "" "NAME;SCENE;GOLDEN;MAX_ABS;MIN_SNR_DB" "ARGS;COMMAND;BLOCK_SIZES" ${ARGN})
  if(NOT G_NAME OR NOT G_GOLDEN OR (NOT G_SCENE AND NOT G_COMMAND))
    message(FATAL_ERROR "segue_add_golden_test: NAME, GOLDEN and one of SCENE or COMMAND are required")
  endif()
  if(NOT G_MAX_ABS)
    set(G_MAX_ABS 2e-5)
  endif()
  if(NOT G_MIN_SNR_DB)
    set(G_MIN_SNR_DB 90)
  endif()
  if(SEGUE_EXECUTABLE)
    set(segue_program ${SEGUE_EXECUTABLE})
  elseif(TARGET segue)
    set(segue_program $<TARGET_FILE:segue>)
  elseif(TARGET Segue::cli)
    set(segue_program $<TARGET_FILE:Segue::cli>)
  else()
    message(FATAL_ERROR "segue_add_golden_test: no `segue` program (build Segue's tools, or set SEGUE_EXECUTABLE)")
  endif()
  string(REPLACE ";" "|" args "${G_ARGS}")
  string(REPLACE ";" "|" command "${G_COMMAND}")
  string(REPLACE ";" "|" block_sizes "${G_BLOCK_SIZES}")
  set(output ${CMAKE_CURRENT_BINARY_DIR}/golden-out/${G_NAME}.flac)
  add_test(NAME golden.${G_NAME}
    COMMAND ${CMAKE_COMMAND} -DSEGUE=${segue_program} -DSCENE=${G_SCENE} -DGOLDEN=${G_GOLDEN}
            -DOUTPUT=${output} -DMAX_ABS=${G_MAX_ABS} -DMIN_SNR_DB=${G_MIN_SNR_DB} -DARGS=${args} -DRENDER_COMMAND=${command}
            -DBLOCK_SIZES=${block_sizes}
            -DUPDATE=${SEGUE_UPDATE_GOLDENS} -DDIFF_WAV=${CMAKE_CURRENT_BINARY_DIR}/golden-out/${G_NAME}.diff.wav
            -DDIFF_PNG=${CMAKE_CURRENT_BINARY_DIR}/golden-out/${G_NAME}.diff.png -P ${SEGUE_GOLDEN_RUNNER})
  set_tests_properties(golden.${G_NAME} PROPERTIES LABELS "golden")
endfunction()
