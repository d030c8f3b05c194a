# LV2 hosting through lilv (included by plugins/CMakeLists.txt).
#
#   segue::lv2      STATIC (PIC)  the bridge: LV2 plug-ins found by lilv, each presented as a plug-in of
#                                 Segue's own C ABI (id "lv2:<URI>"), plus the C++ scan API (Lv2Host.h)
#   segue-lv2.so    MODULE        the bridge as a plug-in library on the host's search path, so the
#                                 registry, PluginNode, the scene's "plugin" type and the validator treat
#                                 LV2 plug-ins like any other
file(GLOB lv2_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lv2/src/*.cpp)
add_library(segue_lv2 STATIC ${lv2_sources})
add_library(segue::lv2 ALIAS segue_lv2)
set_target_properties(segue_lv2 PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(segue_lv2
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/lv2/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/lv2/src)
target_link_libraries(segue_lv2 PUBLIC segue::plugin_sdk PRIVATE PkgConfig::LILV Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(segue_lv2 PRIVATE SEGUE_LV2_MODULE_NAME="segue-lv2.so")

add_library(segue_plugin_lv2 MODULE ${CMAKE_CURRENT_SOURCE_DIR}/lv2/module/Lv2Module.cpp)
set_target_properties(segue_plugin_lv2 PROPERTIES PREFIX "" OUTPUT_NAME "segue-lv2"
  LIBRARY_OUTPUT_DIRECTORY ${SEGUE_PLUGIN_BUILD_DIR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(segue_plugin_lv2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/lv2/src)
target_link_libraries(segue_plugin_lv2 PRIVATE segue_lv2 PkgConfig::LILV)
target_link_options(segue_plugin_lv2 PRIVATE LINKER:--exclude-libs,ALL LINKER:--no-undefined)
if(NOT SEGUE_FUZZ) # the fuzz build links no module (plugins/CMakeLists.txt)
  add_dependencies(segue_plugins segue_plugin_lv2)
endif()
install(TARGETS segue_plugin_lv2 LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/segue/plugins COMPONENT plugins)
