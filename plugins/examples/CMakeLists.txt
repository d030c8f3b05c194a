# An out-of-tree plug-in project, the way a third-party developer builds one: against the installed
# Segue plug-in SDK only (find_package(SeguePluginSdk), or pkg-config segue-plugin-sdk).
#
#   cmake -S plugins/examples -B build/plugin-example -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/plugin-example
#   segue plugin validate build/plugin-example/example-tremolo.so
cmake_minimum_required(VERSION 3.25)
project(SegueExamplePlugins LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(SeguePluginSdk 1.0 REQUIRED)

# A MODULE library exporting only segue_plugin_entry, with no undefined symbols.
segue_add_plugin(example-tremolo SOURCES tremolo/TremoloPlugin.cpp)
target_compile_options(example-tremolo PRIVATE -Wall -Wextra -Wpedantic)
