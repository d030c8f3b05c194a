// DirectRunner: an LV2 plug-in run through lilv alone (ports connected once, run() per block), the
// baseline of `segue bench lv2`.
#include "Lv2Internal.h"

#include <lv2/atom/atom.h>
#include <lv2/buf-size/buf-size.h>
#include <lv2/parameters/parameters.h>

#include <array>

namespace segue::plugins::lv2 {

struct DirectRunner::Impl {
    LilvInstance* instance = nullptr;
    uint32_t frames = 0;
    int32_t minBlock = 1, maxBlock = 0, sequenceSize = 16384;
    float rate = 48000.0f;
    std::array<LV2_Options_Option, 5> options{};
    std::vector<std::vector<float>> inputs, outputs;
    std::vector<float> controls, zeros, scratch;
    std::vector<uint64_t> sequence;
    std::vector<std::vector<uint64_t>> atomOuts;
    LV2_Atom_Sequence* seq() { return reinterpret_cast<LV2_Atom_Sequence*>(sequence.data()); }
    ~Impl() {
        if (instance) {
            lilv_instance_deactivate(instance);
            lilv_instance_free(instance);
        }
    }
};

std::unique_ptr<DirectRunner> DirectRunner::create(const std::string& uriOrId, double sampleRate,
                                                   uint32_t blockFrames, std::string& error) {
    const Lv2PluginInfo* info = findPlugin(uriOrId);
    if (!info) {
        error = "no LV2 plug-in " + uriOrId;
        return nullptr;
    }
    if (!info->supported) {
        error = "refused: " + info->unsupportedReason;
        return nullptr;
    }
    const Entry* entry = nullptr;
    for (const Entry& e : world().entries)
        if (e.info.uri == info->uri) entry = &e;
    std::unique_ptr<DirectRunner> runner(new DirectRunner);
    runner->m_impl = std::make_unique<Impl>();
    Impl& d = *runner->m_impl;
    UridMap& map = UridMap::global();
    d.maxBlock = int32_t(blockFrames);
    d.rate = float(sampleRate);
    d.frames = blockFrames;
    d.options = {LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__minBlockLength),
                                    sizeof(int32_t), map.map(LV2_ATOM__Int), &d.minBlock},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__maxBlockLength),
                                    sizeof(int32_t), map.map(LV2_ATOM__Int), &d.maxBlock},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_BUF_SIZE__sequenceSize),
                                    sizeof(int32_t), map.map(LV2_ATOM__Int), &d.sequenceSize},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, map.map(LV2_PARAMETERS__sampleRate),
                                    sizeof(float), map.map(LV2_ATOM__Float), &d.rate},
                 LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, 0, 0, 0, nullptr}};
    const LV2_Feature mapFeature{LV2_URID__map, map.mapFeature()};
    const LV2_Feature unmapFeature{LV2_URID__unmap, map.unmapFeature()};
    const LV2_Feature optionsFeature{LV2_OPTIONS__options, d.options.data()};
    const LV2_Feature boundedFeature{LV2_BUF_SIZE__boundedBlockLength, nullptr};
    const LV2_Feature* features[] = {&mapFeature, &unmapFeature, &optionsFeature, &boundedFeature, nullptr};
    d.instance = lilv_plugin_instantiate(entry->plugin, sampleRate, features);
    if (!d.instance) {
        error = "lilv_plugin_instantiate failed (the plug-in may need the worker or log features)";
        return nullptr;
    }
    World& w = world();
    const uint32_t ports = lilv_plugin_get_num_ports(entry->plugin);
    d.controls.assign(ports, 0.0f);
    for (const Lv2Param& p : info->params)
        d.controls[p.portIndex] = float(p.defaultValue);
    d.zeros.assign(blockFrames, 0.0f);
    d.scratch.assign(blockFrames, 0.0f);
    d.sequence.assign(16384 / 8, 0);
    d.seq()->atom.type = map.map(LV2_ATOM__Sequence);
    d.seq()->atom.size = sizeof(LV2_Atom_Sequence_Body);
    for (uint32_t i = 0; i < ports; ++i) {
        const LilvPort* port = lilv_plugin_get_port_by_index(entry->plugin, i);
        const bool in = lilv_port_is_a(entry->plugin, port, w.inputPort);
        if (lilv_port_is_a(entry->plugin, port, w.audioPort)) {
            auto& list = in ? d.inputs : d.outputs;
            list.emplace_back(blockFrames, 0.0f);
            lilv_instance_connect_port(d.instance, i, list.back().data());
        } else if (lilv_port_is_a(entry->plugin, port, w.controlPort)) {
            lilv_instance_connect_port(d.instance, i, &d.controls[i]);
        } else if (lilv_port_is_a(entry->plugin, port, w.cvPort)) {
            lilv_instance_connect_port(d.instance, i, in ? d.zeros.data() : d.scratch.data());
        } else if (lilv_port_is_a(entry->plugin, port, w.atomPort)) {
            if (in) {
                lilv_instance_connect_port(d.instance, i, d.sequence.data());
            } else {
                d.atomOuts.emplace_back(16384 / 8, 0);
                lilv_instance_connect_port(d.instance, i, d.atomOuts.back().data());
            }
        }
    }
    lilv_instance_activate(d.instance);
    return runner;
}

DirectRunner::~DirectRunner() = default;

void DirectRunner::run() noexcept {
    for (auto& out : m_impl->atomOuts) {
        auto* atom = reinterpret_cast<LV2_Atom*>(out.data());
        atom->type = 0;
        atom->size = 16384 - sizeof(LV2_Atom);
    }
    lilv_instance_run(m_impl->instance, m_impl->frames);
}

float* DirectRunner::input(int channel) noexcept {
    return m_impl->inputs[size_t(channel)].data();
}
const float* DirectRunner::output(int channel) const noexcept {
    return m_impl->outputs[size_t(channel)].data();
}
int DirectRunner::inputCount() const noexcept {
    return int(m_impl->inputs.size());
}
int DirectRunner::outputCount() const noexcept {
    return int(m_impl->outputs.size());
}

} // namespace segue::plugins::lv2
