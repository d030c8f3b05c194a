#ifndef SEGUE_PLUGIN_FACTORY_H
#define SEGUE_PLUGIN_FACTORY_H
/* The plug-in factory: lists descriptors without creating anything, and creates instances by id.
 * Reached through segue_plugin_entry.get_factory(SEGUE_PLUGIN_FACTORY_ID). */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_PLUGIN_FACTORY_ID "segue.plugin-factory/1"

typedef struct segue_plugin_factory {
    /* [main] How many plug-ins the library holds; fixed between init and deinit. */
    uint32_t (*get_plugin_count)(const struct segue_plugin_factory* factory);
    /* [main] NULL when index >= count. */
    const segue_plugin_descriptor* (*get_plugin_descriptor)(const struct segue_plugin_factory* factory,
                                                            uint32_t index);
    /* [main] A new instance (then call init), or NULL when `plugin_id` is unknown or `host` is
     * incompatible. `host` must stay valid until the instance is destroyed. */
    const segue_plugin* (*create_plugin)(const struct segue_plugin_factory* factory, const segue_host* host,
                                         const char* plugin_id);
} segue_plugin_factory;

#ifdef __cplusplus
}
#endif

#endif
