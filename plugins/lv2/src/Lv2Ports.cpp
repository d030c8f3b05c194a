// The ports of one LV2 instance (see Lv2Ports.h).
#include "Lv2Ports.h"

#include <algorithm>

namespace segue::plugins::lv2 {

Lv2Ports::Lv2Ports(const Entry& entry) : m_count(lilv_plugin_get_num_ports(entry.plugin)) {
    World& w = world();
    for (uint32_t i = 0; i < m_count; ++i) {
        const LilvPort* port = lilv_plugin_get_port_by_index(entry.plugin, i);
        const bool in = lilv_port_is_a(entry.plugin, port, w.inputPort);
        if (lilv_port_is_a(entry.plugin, port, w.audioPort))
            (in ? m_audioIn : m_audioOut).push_back(i);
        else if (lilv_port_is_a(entry.plugin, port, w.cvPort))
            (in ? m_cvIn : m_cvOut).push_back(i);
        else if (lilv_port_is_a(entry.plugin, port, w.atomPort)) {
            if (in && m_midiPort < 0 && lilv_port_supports_event(entry.plugin, port, w.midiEvent))
                m_midiPort = int(i);
            else
                (in ? m_atomIn : m_atomOut).push_back(i);
        }
    }
    m_instrument = entry.info.kind == Lv2Kind::Instrument;
}

void Lv2Ports::allocate(uint32_t maxFrames) {
    m_zeros.assign(maxFrames, 0.0f);
    m_scratch.assign(maxFrames, 0.0f);
    m_silentIn.assign(std::max<size_t>(m_audioIn.size(), 1), m_zeros.data());
    m_scratchOut.assign(std::max<size_t>(m_audioOut.size(), 1), m_scratch.data());
}

void Lv2Ports::connectSegment(LilvInstance* instance, const segue_process& p, uint32_t from) noexcept {
    for (size_t c = 0; c < m_audioIn.size(); ++c) {
        const float* x =
            (m_instrument || c >= p.input_channels || !p.inputs) ? m_zeros.data() : p.inputs[c] + from;
        lilv_instance_connect_port(instance, m_audioIn[c], const_cast<float*>(x));
    }
    for (size_t c = 0; c < m_audioOut.size(); ++c)
        lilv_instance_connect_port(instance, m_audioOut[c],
                                   c < p.output_channels ? p.outputs[c] + from : m_scratch.data());
    for (uint32_t port : m_cvIn)
        lilv_instance_connect_port(instance, port, m_zeros.data());
    for (uint32_t port : m_cvOut)
        lilv_instance_connect_port(instance, port, m_scratch.data());
}

segue_process Lv2Ports::silentProcess(uint32_t frames) noexcept {
    segue_process p{};
    p.frames_count = frames;
    p.inputs = m_silentIn.data();
    p.input_channels = inputChannels();
    p.outputs = m_scratchOut.data();
    p.output_channels = outputChannels();
    return p;
}

} // namespace segue::plugins::lv2
