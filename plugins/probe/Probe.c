/* segue-plugin-probe PATH: loads a plug-in library in a clean process (this program links nothing but
 * libc and libdl), the way `segue plugin validate` checks "loads with RTLD_NOW in a clean process".
 * Prints one line: what it found, or why it failed. Exit status 0 when the library loads, its entry is
 * compatible, init() succeeds and it has a plug-in factory; 1 otherwise. */
#include "segue_plugin/segue_plugin.h"

#include <dlfcn.h>
#include <stdio.h>

int main(int argc, char** argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: segue-plugin-probe PATH\n");
        return 2;
    }
    void* handle = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        printf("dlopen(RTLD_NOW) failed: %s\n", why ? why : "?");
        return 1;
    }
    const segue_plugin_entry_t* entry = (const segue_plugin_entry_t*)dlsym(handle, SEGUE_PLUGIN_ENTRY_SYMBOL);
    if (!entry) {
        printf("no symbol %s\n", SEGUE_PLUGIN_ENTRY_SYMBOL);
        return 1;
    }
    if (!segue_version_is_compatible(entry->abi)) {
        printf("ABI %u.%u is not compatible with %d.%d\n", entry->abi.major, entry->abi.minor, SEGUE_PLUGIN_VERSION_MAJOR,
               SEGUE_PLUGIN_VERSION_MINOR);
        return 1;
    }
    if (!entry->init || !entry->deinit || !entry->get_factory || !entry->init(argv[1])) {
        printf("entry init failed\n");
        return 1;
    }
    const segue_plugin_factory* factory = (const segue_plugin_factory*)entry->get_factory(SEGUE_PLUGIN_FACTORY_ID);
    if (!factory || !factory->get_plugin_count) {
        printf("no %s\n", SEGUE_PLUGIN_FACTORY_ID);
        entry->deinit();
        return 1;
    }
    const unsigned count = factory->get_plugin_count(factory);
    entry->deinit();
    printf("clean process, ABI %u.%u, %u plug-in%s\n", entry->abi.major, entry->abi.minor, count, count == 1 ? "" : "s");
    dlclose(handle);
    return 0;
}
