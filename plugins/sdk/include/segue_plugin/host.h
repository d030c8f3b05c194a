#ifndef SEGUE_PLUGIN_HOST_H
#define SEGUE_PLUGIN_HOST_H
/* What the host gives each instance. The pointer passed to create_plugin stays valid until destroy. */

#include "segue_plugin/version.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct segue_host {
    segue_version abi;
    void* host_data; /* the host's */
    const char* name;
    const char* vendor;
    const char* version;

    /* [any] A host extension by id with revision ("segue.log/1"); NULL when the host has none. */
    const void* (*get_extension)(const struct segue_host* host, const char* extension_id);
    /* [any] Asks the host to deactivate and re-activate the instance soon (on [main]): for example
     * after the latency changed. */
    void (*request_restart)(const struct segue_host* host);
    /* [any] Asks the host to call process() again although the instance returned SEGUE_PROCESS_SLEEP. */
    void (*request_process)(const struct segue_host* host);
} segue_host;

#ifdef __cplusplus
}
#endif

#endif
