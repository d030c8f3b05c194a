#ifndef SEGUE_PLUGIN_ENTRY_H
#define SEGUE_PLUGIN_ENTRY_H
/* The one symbol a plug-in library exports.
 *
 * A plug-in library (a shared object, loaded with dlopen(RTLD_NOW | RTLD_LOCAL)) exports a constant
 * named `segue_plugin_entry` of type segue_plugin_entry_t, with default visibility, and nothing else
 * the host looks at. The host:
 *   1. checks entry.abi with segue_version_is_compatible (and refuses the library otherwise);
 *   2. calls init(path) once [main]; false = the library cannot be used (the host unloads it);
 *   3. asks get_factory(SEGUE_PLUGIN_FACTORY_ID) [main] and lists and creates plug-ins through it;
 *   4. after the last instance is destroyed, calls deinit() once [main] and dlcloses the library.
 * Loading must be cheap: init() does not allocate much, open files or start threads; scanning a library
 * (load, init, list descriptors, deinit) should take well under 100 ms. */

#include "segue_plugin/version.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define SEGUE_PLUGIN_EXPORT __declspec(dllexport)
#else
#define SEGUE_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

typedef struct segue_plugin_entry_t {
    segue_version abi; /* SEGUE_PLUGIN_VERSION_INIT */
    /* [main] `library_path` is the path the host loaded. Called once, before anything else. */
    bool (*init)(const char* library_path);
    /* [main] Called once, after the last instance is destroyed. */
    void (*deinit)(void);
    /* [main] A factory by id with revision (SEGUE_PLUGIN_FACTORY_ID); NULL for an unknown id. */
    const void* (*get_factory)(const char* factory_id);
} segue_plugin_entry_t;

/* The exported symbol's name, for dlsym. */
#define SEGUE_PLUGIN_ENTRY_SYMBOL "segue_plugin_entry"

#ifdef __cplusplus
}
#endif

#endif
