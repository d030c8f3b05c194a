// segue-lv2.so: the LV2 bridge as a plug-in library of Segue's ABI (segue_plugin/entry.h). Its factory
// lists every LV2 plug-in Segue can host, as "lv2:<URI>". With SEGUE_LV2_ONLY=<URI> it lists that one
// plug-in only, and init() fails, saying why on stderr, when the plug-in is missing, refused, or its binary
// does not load with RTLD_NOW: the validator's "load" test of an LV2 plug-in.
#include "Lv2Internal.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

bool moduleInit(const char*) {
    using namespace segue::plugins::lv2;
    (void)world();
    const char* only = std::getenv(kOnlyEnv);
    if (!only || !*only) return true;
    const Lv2PluginInfo* info = findPlugin(only);
    if (!info) {
        std::fprintf(stderr, "no LV2 plug-in <%s> is installed (LV2_PATH or lilv's default folders)\n", only);
        return false;
    }
    if (!info->supported) {
        std::fprintf(stderr, "refused: %s\n", info->unsupportedReason.c_str());
        return false;
    }
    if (const std::string problem = checkBinaryLoads(*info); !problem.empty()) {
        std::fprintf(stderr, "%s\n", problem.c_str());
        return false;
    }
    return true;
}

void moduleDeinit() {}

const void* moduleFactory(const char* id) {
    return id && std::strcmp(id, SEGUE_PLUGIN_FACTORY_ID) == 0 ? segue::plugins::lv2::bridgeFactory()
                                                               : nullptr;
}

} // namespace

extern "C" SEGUE_PLUGIN_EXPORT const segue_plugin_entry_t segue_plugin_entry{
    SEGUE_PLUGIN_VERSION_INIT, &moduleInit, &moduleDeinit, &moduleFactory};
