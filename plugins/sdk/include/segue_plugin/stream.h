#ifndef SEGUE_PLUGIN_STREAM_H
#define SEGUE_PLUGIN_STREAM_H
/* Byte streams for state (segue.state/1). */

#include "segue_plugin/version.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct segue_istream {
    void* ctx; /* the host's */
    /* [main] Reads up to `size` bytes; returns the count read, 0 at the end, -1 on error. */
    int64_t (*read)(const struct segue_istream* stream, void* buffer, uint64_t size);
} segue_istream;

typedef struct segue_ostream {
    void* ctx; /* the host's */
    /* [main] Writes up to `size` bytes; returns the count written, -1 on error. */
    int64_t (*write)(const struct segue_ostream* stream, const void* buffer, uint64_t size);
} segue_ostream;

#ifdef __cplusplus
}
#endif

#endif
