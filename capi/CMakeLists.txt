# segue::segue: the C API (include/segue/segue.h), the outermost layer over core, plugins and music.
#
#   segue_capi         STATIC  segue::segue         the C API objects; links the module libraries
#   segue_capi_shared  SHARED  segue::segue_shared  libsegue.so: everything inside, only segue_* exported
#
# This folder also holds the installed package (see segue_install_package below): headers, libraries, the
# CLI, a CMake package (find_package(Segue) -> Segue::segue, Segue::segue_shared, Segue::core, ...,
# Segue::cli and segue_add_golden_test) and segue.pc.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(NOT TARGET segue_music OR NOT TARGET segue_plugins)
  message(STATUS "Segue: the C API needs segue::music and segue::plugins; not built")
  return()
endif()

file(GLOB SEGUE_CAPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

add_library(segue_capi STATIC ${SEGUE_CAPI_SOURCES})
add_library(segue::segue ALIAS segue_capi)
target_include_directories(segue_capi
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# A C program linking the static library links C++ objects: the C++ runtime comes with it.
target_link_libraries(segue_capi PUBLIC segue::core segue::music segue::plugins stdc++ m)
set_target_properties(segue_capi PROPERTIES OUTPUT_NAME segue EXPORT_NAME segue)

add_library(segue_capi_shared SHARED ${SEGUE_CAPI_SOURCES})
add_library(segue::segue_shared ALIAS segue_capi_shared)
target_include_directories(segue_capi_shared
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(segue_capi_shared PRIVATE segue::core segue::music segue::plugins)
set_target_properties(segue_capi_shared PROPERTIES OUTPUT_NAME segue EXPORT_NAME segue_shared
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/segue.map)
# Only the C functions are exported: the version script keeps segue_*, the static archives stay hidden.
target_link_options(segue_capi_shared PRIVATE LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/segue.map
  LINKER:--exclude-libs,ALL LINKER:--no-undefined)

# ---- the installed package ------------------------------------------------------------------------
set(SEGUE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Segue)

# Runs at the end of the top-level directory, once every target (the CLI in tools/ too) exists.
function(segue_install_package)
  include(GNUInstallDirs) # this runs in the top-level directory's scope
  set(targets segue_core segue_music segue_plugins segue_plugin_sdk segue_capi segue_capi_shared)
  set_target_properties(segue_core PROPERTIES EXPORT_NAME core)
  set_target_properties(segue_music PROPERTIES EXPORT_NAME music)
  set_target_properties(segue_plugins PROPERTIES EXPORT_NAME plugins)
  set_target_properties(segue_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
  if(TARGET segue_lv2) # LV2 hosting, linked into segue::plugins
    set_target_properties(segue_lv2 PROPERTIES EXPORT_NAME lv2)
    list(APPEND targets segue_lv2)
  endif()
  if(TARGET segue)
    set_target_properties(segue PROPERTIES EXPORT_NAME cli)
    list(APPEND targets segue)
  endif()
  install(TARGETS ${targets} EXPORT SegueTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT SegueTargets NAMESPACE Segue:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Segue COMPONENT dev)
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL segue_install_package)

# Public headers of every module (the SDK's own are installed by plugins/).
set(header_dirs ${CMAKE_CURRENT_SOURCE_DIR}/include/segue ${PROJECT_SOURCE_DIR}/core/include/segue
  ${PROJECT_SOURCE_DIR}/music/include/segue ${PROJECT_SOURCE_DIR}/plugins/host/include/segue)
if(EXISTS ${PROJECT_SOURCE_DIR}/plugins/lv2/include/segue)
  list(APPEND header_dirs ${PROJECT_SOURCE_DIR}/plugins/lv2/include/segue)
endif()
install(DIRECTORY ${header_dirs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev FILES_MATCHING PATTERN "*.h")

# The pkg-config modules the static libraries link privately; SegueConfig.cmake finds them again.
set(SEGUE_PACKAGE_PKG_MODULES SNDFILE:sndfile PORTAUDIO:portaudio-2.0 EBUR128:libebur128
  MYSOFA:libmysofa)
if(SEGUE_HAVE_RUBBERBAND)
  list(APPEND SEGUE_PACKAGE_PKG_MODULES RUBBERBAND:rubberband)
endif()
if(TARGET PkgConfig::LILV)
  list(APPEND SEGUE_PACKAGE_PKG_MODULES LILV:lilv-0)
endif()

# The Debian packages behind those modules, named in SegueConfig.cmake for the static libraries.
set(SEGUE_PACKAGE_DEV_PACKAGES "libsndfile1-dev, portaudio19-dev, libebur128-dev, libmysofa-dev")
if(SEGUE_HAVE_RUBBERBAND)
  string(APPEND SEGUE_PACKAGE_DEV_PACKAGES ", librubberband-dev")
endif()
if(TARGET PkgConfig::LILV)
  string(APPEND SEGUE_PACKAGE_DEV_PACKAGES ", liblilv-dev")
endif()

# The bundled content (scenes, the score, sounds, loops) and the game-loop example, in share/segue: the
# example builds and runs from there, or from a copy anywhere (it finds the content through
# SEGUE_DATA_DIR, set by SegueConfig.cmake).
set(SEGUE_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/segue)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/content/ DESTINATION ${SEGUE_DATA_INSTALL_DIR}/content COMPONENT data
  PATTERN "*.py" EXCLUDE PATTERN "make-assets" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/game-loop/ DESTINATION ${SEGUE_DATA_INSTALL_DIR}/examples/game-loop
  COMPONENT data PATTERN "*.py" EXCLUDE)

configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/SegueConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/SegueConfig.cmake INSTALL_DESTINATION ${SEGUE_CMAKE_INSTALL_DIR}
  PATH_VARS SEGUE_DATA_INSTALL_DIR
)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/SegueConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/SegueConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/SegueConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/SegueGolden.cmake ${PROJECT_SOURCE_DIR}/cmake/SegueGoldenRun.cmake
  DESTINATION ${SEGUE_CMAKE_INSTALL_DIR} COMPONENT dev)

set(SEGUE_PC_REQUIRES_PRIVATE)
foreach(module ${SEGUE_PACKAGE_PKG_MODULES})
  string(REGEX REPLACE "^[A-Z0-9_]+:" "" name ${module})
  string(APPEND SEGUE_PC_REQUIRES_PRIVATE " ${name}")
endforeach()
string(STRIP "${SEGUE_PC_REQUIRES_PRIVATE}" SEGUE_PC_REQUIRES_PRIVATE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/segue.pc.in ${CMAKE_CURRENT_BINARY_DIR}/segue.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/segue.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
