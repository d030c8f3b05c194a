#pragma once
// The ports of one LV2 instance: which are audio, CV and atom inputs and outputs (found once from the
// plug-in's description), the MIDI input among the atom ports, and the silent and scratch buffers that
// stand in for the channels the host does not pass. connectSegment() points the audio and CV ports at one
// segment of a process() call.
//
// Threads: scan/allocate [control]; connectSegment and silentProcess [audio] (allocation-free).
#include "Lv2Internal.h"

#include <cstdint>
#include <vector>

namespace segue::plugins::lv2 {

class Lv2Ports {
public:
    explicit Lv2Ports(const Entry& entry);

    // [control] The stand-in buffers for blocks up to `maxFrames`.
    void allocate(uint32_t maxFrames);
    // [audio] Connects the audio and CV ports to frames [from, from + n) of `p`'s buffers.
    void connectSegment(LilvInstance* instance, const segue_process& p, uint32_t from) noexcept;
    // A silent process call of `frames` into the scratch buffer (settling after activation).
    segue_process silentProcess(uint32_t frames) noexcept;

    uint32_t inputChannels() const noexcept { return m_instrument ? 0u : uint32_t(m_audioIn.size()); }
    uint32_t outputChannels() const noexcept { return uint32_t(m_audioOut.size()); }
    uint32_t count() const noexcept { return m_count; }
    int midiPort() const noexcept { return m_midiPort; }
    const std::vector<uint32_t>& atomIn() const noexcept { return m_atomIn; }
    const std::vector<uint32_t>& atomOut() const noexcept { return m_atomOut; }

private:
    uint32_t m_count = 0;
    std::vector<uint32_t> m_audioIn, m_audioOut, m_cvIn, m_cvOut, m_atomIn, m_atomOut;
    int m_midiPort = -1;
    bool m_instrument = false;
    std::vector<float> m_zeros, m_scratch;
    std::vector<const float*> m_silentIn;
    std::vector<float*> m_scratchOut;
};

} // namespace segue::plugins::lv2
