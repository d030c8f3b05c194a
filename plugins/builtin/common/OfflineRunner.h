#pragma once
// OfflineRunner: drives one active plug-in through the C ABI outside any graph, for the built-ins' tests
// (tests/plugins/builtin) and `segue bench plugins`. It owns planar input and output buffers of the
// plug-in's declared channel counts and one event list per call (MIDI, parameter values, transport).
//
// Threads: one thread at a time; process() is the only call that reaches the plug-in's [audio] side, the
// caller makes its own thread the audio thread. Allocation happens in the constructor and when events
// are added, never inside process().

#include "segue_plugin/segue_plugin.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace segue::builtin {

class OfflineRunner {
public:
    union AnyEvent {
        segue_event_header header;
        segue_event_midi midi;
        segue_event_param_value param;
        segue_event_transport transport;
    };

    // `plugin` must be active with maxFrames >= the largest block passed to process().
    OfflineRunner(const segue_plugin* plugin, uint32_t inputChannels, uint32_t outputChannels,
                  uint32_t maxFrames)
        : m_plugin(plugin), m_in(inputChannels, std::vector<float>(maxFrames, 0.0f)),
          m_out(outputChannels, std::vector<float>(maxFrames, 0.0f)) {
        for (auto& c : m_in)
            m_inPointers.push_back(c.data());
        for (auto& c : m_out)
            m_outPointers.push_back(c.data());
        m_events.reserve(256);
    }

    std::vector<float>& in(uint32_t channel) { return m_in[channel]; }
    const std::vector<float>& out(uint32_t channel) const { return m_out[channel]; }
    uint32_t inputChannels() const { return uint32_t(m_in.size()); }
    uint32_t outputChannels() const { return uint32_t(m_out.size()); }

    // Events for the next process() call (kept sorted by frame, stable).
    void midi(uint32_t frame, uint8_t status, uint8_t data1, uint8_t data2) {
        AnyEvent e{};
        e.midi.header = segue_event_header{uint32_t(sizeof(segue_event_midi)), frame, SEGUE_EVENT_MIDI, 0};
        e.midi.data[0] = status, e.midi.data[1] = data1, e.midi.data[2] = data2;
        add(e);
    }
    void param(uint32_t frame, uint32_t id, double value) {
        AnyEvent e{};
        e.param.header =
            segue_event_header{uint32_t(sizeof(segue_event_param_value)), frame, SEGUE_EVENT_PARAM_VALUE, 0};
        e.param.param_id = id, e.param.value = value;
        add(e);
    }
    void transport(uint32_t frame, double tempoBpm, double songPositionBeats, bool playing = true) {
        AnyEvent e{};
        e.transport.header =
            segue_event_header{uint32_t(sizeof(segue_event_transport)), frame, SEGUE_EVENT_TRANSPORT, 0};
        e.transport.flags = playing ? SEGUE_TRANSPORT_PLAYING : 0u;
        e.transport.tempo_bpm = tempoBpm;
        e.transport.song_position_beats = songPositionBeats;
        e.transport.bar_index = int64_t(songPositionBeats / 4.0);
        e.transport.bar_start_beats = 4.0 * double(e.transport.bar_index);
        e.transport.time_signature_numerator = 4, e.transport.time_signature_denominator = 4;
        add(e);
    }

    // Runs one block on in(): the events added since the last call, then clears them. The input-silent
    // flag is computed from the input.
    segue_process_status process(uint32_t frames) {
        bool silent = true;
        for (const auto& c : m_in)
            for (uint32_t i = 0; i < frames && silent; ++i)
                silent = c[i] == 0.0f;
        segue_process p{};
        p.steady_frame = m_frame;
        p.frames_count = frames;
        p.flags = silent ? SEGUE_PROCESS_INPUT_SILENT : 0u;
        p.input_channels = uint32_t(m_in.size());
        p.inputs = m_in.empty() ? nullptr : m_inPointers.data();
        p.output_channels = uint32_t(m_out.size());
        p.outputs = m_outPointers.data();
        const segue_input_events in{this, &OfflineRunner::size, &OfflineRunner::get};
        const segue_output_events out{this, &OfflineRunner::push};
        p.in_events = &in;
        p.out_events = &out;
        const segue_process_status status = m_plugin->process(m_plugin, &p);
        m_events.clear();
        m_frame += frames;
        return status;
    }

    // Feeds `input` (planar, per channel; a channel missing repeats the last) through the plug-in in
    // blocks of `block` frames and returns the output, planar.
    std::vector<std::vector<float>> run(const std::vector<std::vector<float>>& input, uint32_t block) {
        const size_t total = input.empty() ? 0 : input[0].size();
        std::vector<std::vector<float>> output(m_out.size(), std::vector<float>(total, 0.0f));
        for (size_t done = 0; done < total; done += block) {
            const uint32_t n = uint32_t(std::min<size_t>(block, total - done));
            for (size_t c = 0; c < m_in.size(); ++c) {
                const auto& src = input[std::min(c, input.size() - 1)];
                std::copy(src.begin() + long(done), src.begin() + long(done + n), m_in[c].begin());
            }
            process(n);
            for (size_t c = 0; c < m_out.size(); ++c)
                std::copy(m_out[c].begin(), m_out[c].begin() + n, output[c].begin() + long(done));
        }
        return output;
    }

private:
    void add(const AnyEvent& e) {
        auto at = std::upper_bound(m_events.begin(), m_events.end(), e.header.frame,
                                   [](uint32_t f, const AnyEvent& x) { return f < x.header.frame; });
        m_events.insert(at, e);
    }
    static uint32_t size(const segue_input_events* l) {
        return uint32_t(static_cast<OfflineRunner*>(l->ctx)->m_events.size());
    }
    static const segue_event_header* get(const segue_input_events* l, uint32_t i) {
        auto* r = static_cast<OfflineRunner*>(l->ctx);
        return i < r->m_events.size() ? &r->m_events[i].header : nullptr;
    }
    static bool push(const segue_output_events*, const segue_event_header*) { return true; }

    const segue_plugin* m_plugin;
    std::vector<std::vector<float>> m_in, m_out;
    std::vector<const float*> m_inPointers;
    std::vector<float*> m_outPointers;
    std::vector<AnyEvent> m_events;
    int64_t m_frame = 0;
};

} // namespace segue::builtin
