# The `segue` command line.
file(GLOB_RECURSE SEGUE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/segue/*.cpp)
# The pictures (`segue compare --diff-png`, `--timeline`): libpng, FreeType and kissfft, in a library of
# their own that the CLI and tests/tools link (their flags stay off the other sources).
set(picture_sources)
foreach(name DiffPicture PngWriter TextRenderer TimelineCanvas TimelinePicture)
  list(APPEND picture_sources ${CMAKE_CURRENT_SOURCE_DIR}/segue/commands/${name}.cpp)
endforeach()
list(REMOVE_ITEM SEGUE_CLI_SOURCES ${picture_sources})
add_library(segue_cli_pictures STATIC ${picture_sources})
target_include_directories(segue_cli_pictures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/segue/commands)
target_link_libraries(segue_cli_pictures PUBLIC segue::core PRIVATE PkgConfig::PNG PkgConfig::FREETYPE
  PkgConfig::KISSFFT)
add_executable(segue ${SEGUE_CLI_SOURCES})
# core/src: the benchmarks reuse the signal analysis of the accuracy tests (core/src/dsp/SignalAnalysis.h).
target_include_directories(segue PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/segue ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(segue PRIVATE segue::core segue_cli_pictures CLI11::CLI11 nlohmann_json::nlohmann_json
  PkgConfig::ALSA PkgConfig::JACK
  PkgConfig::KISSFFT) # segue bench binaural: the partitioned-FFT form it times against direct convolution
foreach(module music plugins)
  if(TARGET segue_${module})
    target_link_libraries(segue PRIVATE segue::${module})
  endif()
endforeach()
if(SEGUE_HAVE_HTTPLIB) # segue monitor's page (tools/segue/commands/MonitorCommand.cpp)
  target_link_libraries(segue PRIVATE PkgConfig::HTTPLIB)
  target_compile_definitions(segue PRIVATE SEGUE_HAVE_MONITOR=1)
endif()
if(SEGUE_HAVE_OPENAL)
  target_link_libraries(segue PRIVATE PkgConfig::OPENAL)
  target_compile_definitions(segue PRIVATE SEGUE_HAVE_OPENAL=1)
endif()
# Builds the demo content's assets from code (content/make-assets is the committed generator).
add_executable(segue-make-assets ${CMAKE_CURRENT_SOURCE_DIR}/make-assets/main.cpp)
target_link_libraries(segue-make-assets PRIVATE segue::core)
if(TARGET segue_music)
  target_link_libraries(segue-make-assets PRIVATE segue::music) # acid chunks for content/loops
endif()
