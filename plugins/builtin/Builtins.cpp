// The built-in plug-ins linked into segue::plugins, in listing order.
#include "common/Builtin.h"
#include "segue/plugins/PluginHost.h"

namespace segue::plugins {

std::vector<const segue_plugin_factory*> builtinFactories() {
    using namespace segue::builtin;
    return {synthFactory(),  samplerFactory(),    filterFactory(), eqFactory(),   delayFactory(),
            reverbFactory(), compressorFactory(), chorusFactory(), driveFactory()};
}

} // namespace segue::plugins
