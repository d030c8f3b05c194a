#pragma once
// Helpers for the plug-in host tests: where the built-in modules and the test plug-ins
// (tests/fixtures/plugins) are, and a registry that sees the test plug-ins.

#include "TestSupport.h"
#include "segue/plugins/PluginHost.h"
#include "segue/plugins/PluginNode.h"
#include "segue/plugins/PluginScene.h"
#include "segue/plugins/Validator.h"

#include <catch2/catch.hpp>

#include "segue_plugin/segue_plugin.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace segue::test {

// The folder of the test plug-ins (segue-test-<name>.so).
inline std::string testPluginDir() {
    return SEGUE_TEST_PLUGIN_DIR;
}
inline std::string testPlugin(const std::string& name) {
    return testPluginDir() + "/segue-test-" + name + ".so";
}

// The build's plug-in folder (the host's default), and every built-in module in it (segue-*.so but the LV2
// bridge), sorted, so built-ins added later are covered without a change here.
inline std::string builtinPluginDir() {
    return std::string(SEGUE_BINARY_DIR) + "/lib/segue/plugins";
}
inline std::vector<std::string> builtinModules() {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& item : std::filesystem::directory_iterator(builtinPluginDir(), ec)) {
        const std::string name = item.path().filename().string();
        // segue-lv2.so is the LV2 bridge (the system's LV2 plug-ins behind Segue's ABI), tested in
        // tests/plugins/lv2.
        if (name.rfind("segue-", 0) == 0 && item.path().extension() == ".so" && name != "segue-lv2.so")
            out.push_back(item.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
}

// The global registry with SEGUE_PLUGIN_PATH naming the test plug-ins' folder (scanned again when one of
// them is missing), and the "plugin" scene insert type registered.
inline plugins::PluginRegistry& registryWithTestPlugins() {
    plugins::registerSceneTypes();
    plugins::PluginRegistry& registry = plugins::PluginRegistry::global();
    const char* current = std::getenv("SEGUE_PLUGIN_PATH");
    if (!current || std::string(current).find(testPluginDir()) == std::string::npos) {
        std::string value = testPluginDir();
        if (current && *current) value.append(1, ':').append(current);
        ::setenv("SEGUE_PLUGIN_PATH", value.c_str(), 1);
        registry.scan();
    }
    if (!registry.find("org.segue.test.probe")) registry.scan();
    REQUIRE(registry.find("org.segue.test.probe") != nullptr);
    return registry;
}

} // namespace segue::test
