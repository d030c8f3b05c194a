#pragma once
// The atom ports of one LV2 instance: the MIDI input sequence Segue's MIDI events are translated into,
// an empty sequence for the other atom inputs, and the atom outputs (reset to an empty chunk before each
// run()). The buffers are made at instantiation; everything else is [audio] and allocation-free.
#include "Lv2Internal.h"

#include <lv2/atom/atom.h>

#include <cstdint>
#include <vector>

namespace segue::plugins::lv2 {

inline constexpr uint32_t kAtomBytes = 16384;

class Lv2AtomPorts {
public:
    // [control] The buffers, for `atomOutputs` output ports.
    void allocate(size_t atomOutputs);
    // [control] Empties the input sequences and connects every atom port of `instance`.
    void connect(LilvInstance* instance, int midiPort, const std::vector<uint32_t>& atomIn,
                 const std::vector<uint32_t>& atomOut) noexcept;
    // [audio] Empties the MIDI sequence (a new run() segment).
    void clearMidi() noexcept { clear(sequence(m_midi)); }
    // [audio] A MIDI 1.0 channel message at `frame` of the segment; system messages are left out, a full
    // sequence drops (and counts) it.
    void appendMidi(uint32_t frame, const uint8_t* data) noexcept;
    // [audio] Before run(): the outputs' capacity, as the atom spec asks.
    void prepareOutputs() noexcept;
    int64_t droppedMidi() const noexcept { return m_droppedMidi; }

private:
    static LV2_Atom_Sequence* sequence(std::vector<uint64_t>& buffer) {
        return reinterpret_cast<LV2_Atom_Sequence*>(buffer.data());
    }
    static void clear(LV2_Atom_Sequence* s) noexcept;

    std::vector<uint64_t> m_midi, m_empty; // 8-byte aligned atom buffers
    std::vector<std::vector<uint64_t>> m_outputs;
    int64_t m_droppedMidi = 0;
};

} // namespace segue::plugins::lv2
