# The game-loop example, built against an installed Segue only:
#
#   cmake -S examples/game-loop -B build/game-loop -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/game-loop && build/game-loop/game-loop out.wav
#   ctest --test-dir build/game-loop     # its output against expected/game-loop.flac (the golden kit)
cmake_minimum_required(VERSION 3.25)
project(SegueGameLoop LANGUAGES C CXX)

find_package(Segue 0.1 REQUIRED)

add_executable(game-loop main.c)
set_target_properties(game-loop PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
# The shared library holds the engine, the music and the banks; only the C API is visible.
target_link_libraries(game-loop PRIVATE Segue::segue_shared)
target_compile_definitions(game-loop PRIVATE GAME_LOOP_DEFAULT_SCENE="${CMAKE_CURRENT_SOURCE_DIR}/game.json")
target_compile_options(game-loop PRIVATE -Wall -Wextra -Wpedantic)

# The golden kit of the installed package: the game's own offline render against a committed golden.
enable_testing()
segue_add_golden_test(NAME game-loop GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/expected/game-loop.flac
  COMMAND $<TARGET_FILE:game-loop> --seconds 12 --sample-rate 22050)
# The scene on its own, rendered by `segue render` (the kit's usual form).
segue_add_golden_test(NAME game-scene SCENE ${CMAKE_CURRENT_SOURCE_DIR}/game.json
  GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/expected/game-scene.flac ARGS --seconds 6 --sample-rate 22050)
