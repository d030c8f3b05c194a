#ifndef SEGUE_PLUGIN_H
#define SEGUE_PLUGIN_H
/* The Segue plug-in ABI, version 1.1: plain C, documented in these headers (they are the specification).
 *
 *   version.h      ABI version, thread and state vocabulary
 *   entry.h        the one exported symbol, segue_plugin_entry
 *   factory.h      descriptors without instances; create by id
 *   descriptor.h   id, name, vendor, version, kind (instrument / effect / transformer), features
 *   plugin.h       lifecycle: init, activate, process, reset, deactivate, destroy
 *   process.h      planar float audio, status (continue / sleep / error), silent-input flag
 *   events.h       MIDI 1.0, parameter values, transport; output events
 *   host.h         what the host gives: extensions, restart and process requests
 *   stream.h       byte streams for state
 *   ext/<name>.h   extensions by id with revision: audio-ports, params, midi-mappings, state, latency,
 *                  tail, sidechain (plug-in, 1.1); log, thread-check (host)
 *
 * Extension ids are "segue.<name>/<revision>". A new extension, or a changed one, gets a new id (a new
 * revision); a plug-in may answer several revisions. Drafts are named "segue.<name>.draft/<n>" until
 * they are frozen. Plug-ins answer NULL to ids they do not know, and so do hosts. */

#include "segue_plugin/descriptor.h"
#include "segue_plugin/entry.h"
#include "segue_plugin/events.h"
#include "segue_plugin/factory.h"
#include "segue_plugin/host.h"
#include "segue_plugin/plugin.h"
#include "segue_plugin/process.h"
#include "segue_plugin/stream.h"
#include "segue_plugin/version.h"

#include "segue_plugin/ext/audio-ports.h"
#include "segue_plugin/ext/latency.h"
#include "segue_plugin/ext/log.h"
#include "segue_plugin/ext/midi-mappings.h"
#include "segue_plugin/ext/params.h"
#include "segue_plugin/ext/sidechain.h"
#include "segue_plugin/ext/state.h"
#include "segue_plugin/ext/tail.h"
#include "segue_plugin/ext/thread-check.h"

#endif
