# segue::music: the music clock, cues, containers, transitions, layers and stingers, short-cue banks and
# acid-style loops. Depends on segue::core; Rubber Band stretches loops.
file(GLOB_RECURSE SEGUE_MUSIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT SEGUE_HAVE_RUBBERBAND) # loops through VarispeedStretch.cpp; no real-time stretcher
  list(FILTER SEGUE_MUSIC_SOURCES EXCLUDE REGEX "/src/loops/(RubberBandStretch|RealtimeLoopStretcher)\\.cpp$")
endif()
if(NOT SEGUE_MUSIC_SOURCES)
  return()
endif()
add_library(segue_music STATIC ${SEGUE_MUSIC_SOURCES})
add_library(segue::music ALIAS segue_music)
target_include_directories(segue_music
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(segue_music
  PUBLIC segue::core
  PRIVATE PkgConfig::SNDFILE nlohmann_json::nlohmann_json)
if(SEGUE_HAVE_RUBBERBAND)
  target_link_libraries(segue_music PRIVATE PkgConfig::RUBBERBAND)
endif()
target_compile_definitions(segue_music PRIVATE SEGUE_HAVE_RUBBERBAND=$<BOOL:${SEGUE_HAVE_RUBBERBAND}>)
