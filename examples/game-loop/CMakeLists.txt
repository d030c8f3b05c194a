# The game-loop example, built against an installed Segue only, from the source tree, from the installed
# copy (<prefix>/share/segue/examples/game-loop) or from a copy of that folder anywhere:
#
#   cmake -S examples/game-loop -B build/game-loop -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/game-loop && build/game-loop/game-loop out.wav
#   ctest --test-dir build/game-loop     # its output against expected/game-loop.flac (the golden kit)
#
# The program links libsegue.so with the prefix's lib/ as its run path (CMake's default for a build
# tree): it runs from the build folder as it is. A copy installed elsewhere needs the run path set
# (INSTALL_RPATH below) or LD_LIBRARY_PATH=<prefix>/lib.
cmake_minimum_required(VERSION 3.25)
project(SegueGameLoop LANGUAGES C CXX)

find_package(Segue 0.1 REQUIRED)

add_executable(game-loop main.c)
set_target_properties(game-loop PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
# The shared library holds the engine, the music and the banks; only the C API is visible.
target_link_libraries(game-loop PRIVATE Segue::segue_shared)
# game.json names its sounds as ../../content/...: next to this folder in the source tree and in
# share/segue. A copy elsewhere uses the installed scene (SEGUE_DATA_DIR, from find_package(Segue)).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../../content/score)
  set(GAME_LOOP_SCENE ${CMAKE_CURRENT_SOURCE_DIR}/game.json)
else()
  set(GAME_LOOP_SCENE ${SEGUE_DATA_DIR}/examples/game-loop/game.json)
endif()
target_compile_definitions(game-loop PRIVATE GAME_LOOP_DEFAULT_SCENE="${GAME_LOOP_SCENE}")
get_target_property(segue_shared_location Segue::segue_shared LOCATION)
get_filename_component(segue_libdir ${segue_shared_location} DIRECTORY)
set_target_properties(game-loop PROPERTIES INSTALL_RPATH ${segue_libdir})
install(TARGETS game-loop RUNTIME DESTINATION bin)
target_compile_options(game-loop PRIVATE -Wall -Wextra -Wpedantic)

# The golden kit of the installed package: the game's own offline render against a committed golden.
enable_testing()
segue_add_golden_test(NAME game-loop GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/expected/game-loop.flac
  COMMAND $<TARGET_FILE:game-loop> --seconds 12 --sample-rate 22050)
# The scene on its own, rendered by `segue render` (the kit's usual form).
segue_add_golden_test(NAME game-scene SCENE ${GAME_LOOP_SCENE}
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/expected/game-scene.flac ARGS --seconds 6 --sample-rate 22050)
