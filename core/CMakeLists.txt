# segue::core: the mixer graph, voices, buses, drivers, audio files and scene files.
file(GLOB_RECURSE SEGUE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(segue_core STATIC ${SEGUE_CORE_SOURCES})
add_library(segue::core ALIAS segue_core)
target_include_directories(segue_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(segue_core PUBLIC cxx_std_20)
target_link_libraries(segue_core
  PUBLIC Threads::Threads
  PRIVATE PkgConfig::SNDFILE PkgConfig::PORTAUDIO PkgConfig::EBUR128 PkgConfig::MYSOFA
  nlohmann_json::nlohmann_json)
