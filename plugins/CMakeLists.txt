# The plug-in SDK, the host and the built-in plug-ins.
#
#   segue::plugin_sdk  INTERFACE  the C ABI headers (the specification) and the header-only C++ helper layer
#   segue::plugins     STATIC     the host: discovery, loading, PluginNode, scene integration, the validator,
#                                 and the built-in plug-ins linked in
#   segue-<name>.so    MODULE     each built-in plug-in again as a loadable library, in lib/segue/plugins
#                                 of the build tree (the host's default search folder)
include(GNUInstallDirs)

add_library(segue_plugin_sdk INTERFACE)
add_library(segue::plugin_sdk ALIAS segue_plugin_sdk)
target_include_directories(segue_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sdk/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

set(SEGUE_BUILTIN_PLUGINS synth sampler filter eq delay reverb compressor chorus drive)
set(SEGUE_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/lib/segue/plugins)
set(SEGUE_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/segue/plugins)
set(SEGUE_PLUGIN_BUILD_DIR ${SEGUE_PLUGIN_BUILD_DIR} PARENT_SCOPE)

set(builtin_sources)
foreach(name ${SEGUE_BUILTIN_PLUGINS})
  file(GLOB source CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/builtin/${name}/*.cpp)
  list(APPEND builtin_sources ${source})
  set(SEGUE_BUILTIN_SOURCE_${name} ${source})
endforeach()

file(GLOB_RECURSE host_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/src/*.cpp)
add_library(segue_plugins STATIC ${host_sources} ${builtin_sources} ${CMAKE_CURRENT_SOURCE_DIR}/builtin/Builtins.cpp)
add_library(segue::plugins ALIAS segue_plugins)
target_include_directories(segue_plugins
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/host/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/host/src ${CMAKE_CURRENT_SOURCE_DIR}/builtin)
target_link_libraries(segue_plugins
  PUBLIC segue::core segue::plugin_sdk
  PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# LV2 hosting through lilv (plugins/lv2): segue::lv2 and the bridge module segue-lv2.so.
include(${CMAKE_CURRENT_SOURCE_DIR}/lv2/Lv2.cmake)
target_link_libraries(segue_plugins PUBLIC segue::lv2)
target_compile_definitions(segue_plugins PRIVATE
  SEGUE_PLUGIN_DEFAULT_DIRS="${SEGUE_PLUGIN_BUILD_DIR}:${SEGUE_PLUGIN_INSTALL_DIR}")

# Each built-in as a module: one exported symbol (segue_plugin_entry), everything else hidden, no
# undefined symbols (RTLD_NOW must succeed in a clean process).
foreach(name ${SEGUE_BUILTIN_PLUGINS})
  add_library(segue_plugin_${name} MODULE ${SEGUE_BUILTIN_SOURCE_${name}} ${CMAKE_CURRENT_SOURCE_DIR}/builtin/ModuleEntry.cpp)
  set_target_properties(segue_plugin_${name} PROPERTIES PREFIX "" OUTPUT_NAME "segue-${name}"
    LIBRARY_OUTPUT_DIRECTORY ${SEGUE_PLUGIN_BUILD_DIR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(segue_plugin_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/builtin
    ${PROJECT_SOURCE_DIR}/core/include)
  target_compile_definitions(segue_plugin_${name} PRIVATE SEGUE_BUILTIN_FACTORY=${name}Factory)
  target_link_libraries(segue_plugin_${name} PRIVATE segue::plugin_sdk)
  target_link_options(segue_plugin_${name} PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined)
  # The fuzz build (clang, ASan in the executables only) links no module: its targets use the built-ins
  # linked into segue::plugins, and a module with --no-undefined cannot see clang's ASan runtime.
  if(NOT SEGUE_FUZZ)
    add_dependencies(segue_plugins segue_plugin_${name})
  endif()
endforeach()
# The sampler decodes its zones' files with segue::decodeAudioFile.
target_link_libraries(segue_plugin_sampler PRIVATE segue::core nlohmann_json::nlohmann_json)

foreach(name ${SEGUE_BUILTIN_PLUGINS})
  install(TARGETS segue_plugin_${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/segue/plugins COMPONENT plugins)
endforeach()

# ---- the SDK for third-party developers: headers + CMake package + pkg-config (component "sdk") ----
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/sdk/include/segue_plugin DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT sdk)
include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/sdk/cmake/SeguePluginSdkConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/SeguePluginSdkConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/SeguePluginSdk PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/SeguePluginSdkConfigVersion.cmake
  VERSION 1.1.0 COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT) # the plug-in ABI version (version.h)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/SeguePluginSdkConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/SeguePluginSdkConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/SeguePluginSdk COMPONENT sdk)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/sdk/segue-plugin-sdk.pc.in ${CMAKE_CURRENT_BINARY_DIR}/segue-plugin-sdk.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/segue-plugin-sdk.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
  COMPONENT sdk)

# segue-plugin-probe: the clean process of `segue plugin validate`'s load test (C, libc + libdl only),
# next to the segue program.
add_executable(segue-plugin-probe ${CMAKE_CURRENT_SOURCE_DIR}/probe/Probe.c)
target_link_libraries(segue-plugin-probe PRIVATE segue::plugin_sdk ${CMAKE_DL_LIBS})
set_target_properties(segue-plugin-probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
add_dependencies(segue_plugins segue-plugin-probe)
target_compile_definitions(segue_plugins PRIVATE SEGUE_PLUGIN_PROBE_PATH="${PROJECT_BINARY_DIR}/tools/segue-plugin-probe")
install(TARGETS segue-plugin-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT plugins)
