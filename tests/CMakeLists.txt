include(Catch)
# One test binary per module; test files mirror the source tree (tests/core/...).
file(GLOB_RECURSE SEGUE_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_executable(segue_core_tests ${SEGUE_CORE_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
target_include_directories(segue_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
  ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(segue_core_tests PRIVATE segue::core Catch2::Catch2WithMain)
target_compile_definitions(segue_core_tests PRIVATE
  SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
catch_discover_tests(segue_core_tests PROPERTIES LABELS "unit")

# The other modules' tests, each in a binary of its own (tests/<module>/...).
foreach(module music plugins)
  file(GLOB_RECURSE module_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(module_tests AND TARGET segue_${module})
    add_executable(segue_${module}_tests ${module_tests} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
    target_include_directories(segue_${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
      ${PROJECT_SOURCE_DIR}/${module}/src ${PROJECT_SOURCE_DIR}/core/src)
    target_link_libraries(segue_${module}_tests PRIVATE segue::${module} Catch2::Catch2WithMain)
    target_compile_definitions(segue_${module}_tests PRIVATE
      SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
    catch_discover_tests(segue_${module}_tests PROPERTIES LABELS "unit;${module}")
  endif()
endforeach()

# Real-time safety: this binary interposes malloc, free, pthread locks and read/write, so it is kept apart.
add_executable(segue_rt_tests ${CMAKE_CURRENT_SOURCE_DIR}/rt/RealtimeSafetyTests.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rt/Interpose.cpp ${CMAKE_CURRENT_SOURCE_DIR}/rt/PortAudioTests.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
target_include_directories(segue_rt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(segue_rt_tests PRIVATE segue::core Catch2::Catch2WithMain ${CMAKE_DL_LIBS})
target_compile_definitions(segue_rt_tests PRIVATE
  SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
# PortAudio's default device is ALSA's file plugin over the null device, configured in a HOME of its own.
set(SEGUE_ALSA_HOME ${CMAKE_CURRENT_BINARY_DIR}/alsa-home)
file(MAKE_DIRECTORY ${SEGUE_ALSA_HOME})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/rt/asoundrc.in ${SEGUE_ALSA_HOME}/.asoundrc @ONLY)
catch_discover_tests(segue_rt_tests PROPERTIES LABELS "rt" ENVIRONMENT "HOME=${SEGUE_ALSA_HOME}")

# Golden-audio tests: the bundled scenes against committed renders (tests/golden/expected/).
include(SegueGolden)
file(GLOB SEGUE_GOLDEN_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/golden/scenes/*.json)
foreach(scene ${SEGUE_GOLDEN_SCENES})
  get_filename_component(name ${scene} NAME_WE)
  segue_add_golden_test(NAME ${name} SCENE ${scene}
    GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/${name}.flac)
endforeach()
# The demo's first 4 seconds at 24 kHz (the whole demo is rendered by tools/bootstrap.sh).
segue_add_golden_test(NAME demo SCENE ${PROJECT_SOURCE_DIR}/content/demo.json
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden/expected/demo.flac ARGS --seconds 4 --sample-rate 24000)

# The command line: exit statuses and messages for good and bad input.
add_test(NAME cli.bad-input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:segue>
  ${CMAKE_CURRENT_BINARY_DIR}/cli-scratch ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.bad-input PROPERTIES LABELS "cli")

# Numerical stress (label "stress"): a short form here; -DSEGUE_LONG_TESTS=ON for 10 minutes per pattern.
file(GLOB SEGUE_STRESS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stress/*.cpp)
add_executable(segue_stress_tests ${SEGUE_STRESS_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/support/TestSupport.cpp)
target_include_directories(segue_stress_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(segue_stress_tests PRIVATE segue::core Catch2::Catch2WithMain)
target_compile_definitions(segue_stress_tests PRIVATE SEGUE_LONG_TESTS=$<BOOL:${SEGUE_LONG_TESTS}>
  SEGUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SEGUE_BINARY_DIR="${PROJECT_BINARY_DIR}")
catch_discover_tests(segue_stress_tests PROPERTIES LABELS "stress")

# Fuzz targets. In the normal build they replay the committed corpus (tests/fuzz/corpus/<target>/);
# configured with clang and -DSEGUE_FUZZ=ON they are libFuzzer binaries (see docs/reliability.md).
option(SEGUE_FUZZ "Build the fuzz targets with libFuzzer (clang)" OFF)
foreach(target scene audio)
  if(target STREQUAL "scene")
    set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/FuzzScene.cpp)
  else()
    set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/FuzzAudioFile.cpp)
  endif()
  if(SEGUE_FUZZ)
    add_executable(segue_fuzz_${target} ${source})
    target_compile_options(segue_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(segue_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    add_executable(segue_fuzz_${target} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/ReplayMain.cpp)
  endif()
  target_link_libraries(segue_fuzz_${target} PRIVATE segue::core)
  add_test(NAME fuzz.replay.${target} COMMAND segue_fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  set_tests_properties(fuzz.replay.${target} PROPERTIES LABELS "fuzz")
endforeach()
