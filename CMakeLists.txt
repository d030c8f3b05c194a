cmake_minimum_required(VERSION 3.25)
project(Segue VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEGUE_BUILD_TESTS "Build the test suite" ON)
option(SEGUE_BUILD_TOOLS "Build the segue command line" ON)
option(SEGUE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SEGUE_TSAN "Build with ThreadSanitizer (the tsan preset: threaded tests, tools/ci/tsan.sh)" OFF)
option(SEGUE_WITH_OPENAL "Compare against OpenAL Soft in segue bench mixer, binaural and spatial when installed" ON)
# Rubber Band (GPL-2.0-or-later) stretches acid loops; without it loops are resampled (varispeed: the pitch
# follows the tempo) and the whole of Segue stays under its own licence (README.md, docs/music.md).
option(SEGUE_WITH_RUBBERBAND "Stretch loops with Rubber Band (GPL-2.0-or-later); OFF: varispeed" ON)
option(SEGUE_WITH_MONITOR "Build segue monitor's web page when cpp-httplib is installed" ON)
option(SEGUE_LONG_TESTS "Register the long forms of the soak and stress tests" OFF)
option(SEGUE_FUZZ "Build the fuzz targets as libFuzzer binaries (clang; docs/reliability.md)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Golden audio must not depend on instruction fusion or fast-math reassociation.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

if(SEGUE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SEGUE_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(SEGUE_FUZZ)
  # Coverage for libFuzzer in every library the targets reach; the targets link the fuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SegueDependencies)

add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(music)
add_subdirectory(capi)
if(SEGUE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(SEGUE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
