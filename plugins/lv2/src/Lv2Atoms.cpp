// Atom and MIDI translation for one LV2 instance (see Lv2Atoms.h).
#include "Lv2Atoms.h"

#include <lv2/atom/util.h>
#include <lv2/midi/midi.h>

#include <cstring>

namespace segue::plugins::lv2 {

namespace {

struct AtomUrids {
    LV2_URID sequence, chunk, midiEvent;
    AtomUrids() {
        UridMap& m = UridMap::global();
        sequence = m.map(LV2_ATOM__Sequence);
        chunk = m.map(LV2_ATOM__Chunk);
        midiEvent = m.map(LV2_MIDI__MidiEvent);
    }
};

const AtomUrids& urids() {
    static const AtomUrids u;
    return u;
}

} // namespace

void Lv2AtomPorts::allocate(size_t atomOutputs) {
    (void)urids(); // mapped here, on [control]
    m_midi.assign(kAtomBytes / 8, 0);
    m_empty.assign(kAtomBytes / 8, 0);
    m_outputs.assign(atomOutputs, std::vector<uint64_t>(kAtomBytes / 8, 0));
}

void Lv2AtomPorts::clear(LV2_Atom_Sequence* s) noexcept {
    s->atom.type = urids().sequence;
    s->atom.size = sizeof(LV2_Atom_Sequence_Body);
    s->body.unit = 0;
    s->body.pad = 0;
}

void Lv2AtomPorts::connect(LilvInstance* instance, int midiPort, const std::vector<uint32_t>& atomIn,
                           const std::vector<uint32_t>& atomOut) noexcept {
    clear(sequence(m_midi));
    clear(sequence(m_empty));
    if (midiPort >= 0) lilv_instance_connect_port(instance, uint32_t(midiPort), m_midi.data());
    for (uint32_t port : atomIn)
        lilv_instance_connect_port(instance, port, m_empty.data());
    for (size_t k = 0; k < atomOut.size() && k < m_outputs.size(); ++k)
        lilv_instance_connect_port(instance, atomOut[k], m_outputs[k].data());
}

void Lv2AtomPorts::appendMidi(uint32_t frame, const uint8_t* data) noexcept {
    const uint8_t status = data[0];
    if (status < 0x80 || status >= 0xF0) return;
    const uint32_t size = (status & 0xF0) == 0xC0 || (status & 0xF0) == 0xD0 ? 2u : 3u;
    struct {
        LV2_Atom_Event event;
        uint8_t bytes[8];
    } e{};
    e.event.time.frames = int64_t(frame);
    e.event.body.size = size;
    e.event.body.type = urids().midiEvent;
    std::memcpy(e.bytes, data, size);
    if (!lv2_atom_sequence_append_event(sequence(m_midi), kAtomBytes - sizeof(LV2_Atom), &e.event))
        ++m_droppedMidi;
}

void Lv2AtomPorts::prepareOutputs() noexcept {
    for (auto& out : m_outputs) {
        auto* atom = reinterpret_cast<LV2_Atom*>(out.data());
        atom->type = urids().chunk;
        atom->size = kAtomBytes - sizeof(LV2_Atom);
    }
}

} // namespace segue::plugins::lv2
