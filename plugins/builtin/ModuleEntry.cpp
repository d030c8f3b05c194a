// The exported entry of one built-in plug-in built as a loadable module. SEGUE_BUILTIN_FACTORY names
// its factory function (set by plugins/CMakeLists.txt).
#include "common/Builtin.h"

SEGUE_PLUGIN_ENTRY(segue::builtin::SEGUE_BUILTIN_FACTORY())
