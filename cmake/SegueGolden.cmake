# segue_add_golden_test(NAME <name> SCENE <scene.json> GOLDEN <golden.flac>
#                       [MAX_ABS <x>] [MIN_SNR_DB <y>] [ARGS <render args>...])
#
# Adds a ctest that renders SCENE with `segue render` (24-bit FLAC) and compares it with GOLDEN using
# `segue compare`: the test passes when the largest sample difference is at most MAX_ABS (default 2e-5,
# about -94 dBFS) and the SNR is at least MIN_SNR_DB (default 90 dB). Configure with
# -DSEGUE_UPDATE_GOLDENS=ON to rewrite the goldens from the current engine instead of comparing.
option(SEGUE_UPDATE_GOLDENS "Golden-audio tests rewrite their goldens instead of comparing" OFF)
set(SEGUE_GOLDEN_RUNNER ${CMAKE_CURRENT_LIST_DIR}/SegueGoldenRun.cmake)

function(segue_add_golden_test)
  cmake_parse_arguments(G "" "NAME;SCENE;GOLDEN;MAX_ABS;MIN_SNR_DB" "ARGS" ${ARGN})
  if(NOT G_MAX_ABS)
    set(G_MAX_ABS 2e-5)
  endif()
  if(NOT G_MIN_SNR_DB)
    set(G_MIN_SNR_DB 90)
  endif()
  string(REPLACE ";" "|" args "${G_ARGS}")
  add_test(NAME golden.${G_NAME}
    COMMAND ${CMAKE_COMMAND} -DSEGUE=$<TARGET_FILE:segue> -DSCENE=${G_SCENE} -DGOLDEN=${G_GOLDEN}
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/golden-out/${G_NAME}.flac -DMAX_ABS=${G_MAX_ABS}
            -DMIN_SNR_DB=${G_MIN_SNR_DB} -DARGS=${args} -DUPDATE=${SEGUE_UPDATE_GOLDENS}
            -P ${SEGUE_GOLDEN_RUNNER})
  set_tests_properties(golden.${G_NAME} PROPERTIES LABELS "golden")
endfunction()
