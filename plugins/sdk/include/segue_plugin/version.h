#ifndef SEGUE_PLUGIN_VERSION_H
#define SEGUE_PLUGIN_VERSION_H
/* The version of the Segue plug-in ABI.
 *
 * Every versioned struct of the ABI starts with (or is reached through) a segue_version. A host loads a
 * plug-in whose entry carries the same major version and a minor version it knows, or an older one:
 * minor versions only add (new extensions, new event types, new fields at the end of structs that carry
 * their own size). A new major version is a new ABI. */

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct segue_version {
    uint32_t major;
    uint32_t minor;
    uint32_t revision;
} segue_version;

#define SEGUE_PLUGIN_VERSION_MAJOR 1
/* 1.1: the sidechain input (ext/sidechain.h; SEGUE_PROCESS_SIDECHAIN and the sidechain fields at the end of
 * segue_process). A 1.0 plug-in loads and runs unchanged in a 1.1 host. */
#define SEGUE_PLUGIN_VERSION_MINOR 1
#define SEGUE_PLUGIN_VERSION_REVISION 0
#define SEGUE_PLUGIN_VERSION_INIT                                                                            \
    { SEGUE_PLUGIN_VERSION_MAJOR, SEGUE_PLUGIN_VERSION_MINOR, SEGUE_PLUGIN_VERSION_REVISION }

/* [any] True when a host built against this header can use something built against `v`. */
static inline bool segue_version_is_compatible(segue_version v) {
    return v.major == SEGUE_PLUGIN_VERSION_MAJOR && v.minor <= SEGUE_PLUGIN_VERSION_MINOR;
}

/* Threads named on every function of the ABI:
 *   [main]   the host's control thread: the thread that loaded the library and created the instance.
 *            One at a time.
 *   [audio]  the host's audio thread, the one that calls process(). Never waits: no allocation, lock,
 *            file or console I/O, and no exception may leave a function called there.
 *   [any]    any thread, possibly at the same time as other calls.
 * And instance states: "inactive" (created, or deactivated) and "active" (between activate and
 * deactivate). process() and reset() are called only while active. */

#ifdef __cplusplus
}
#endif

#endif
