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
