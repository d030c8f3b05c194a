#pragma once
// MIDI 1.0 channel voice messages, decoded. Header-only, [any].

#include <cstdint>

namespace segue::sdk {

struct MidiMessage {
    enum class Kind : uint8_t { Other, NoteOff, NoteOn, PolyPressure, ControlChange, ProgramChange, ChannelPressure, PitchBend };
    Kind kind = Kind::Other;
    uint8_t channel = 0;
    uint8_t data1 = 0; // note, controller, program, pressure
    uint8_t data2 = 0; // velocity, value
    int pitchBend = 0; // -8192 .. 8191 (PitchBend)

    // Anything malformed decodes as Other; data bytes are masked to 7 bits; note-on velocity 0 is NoteOff.
    static MidiMessage decode(const uint8_t data[3]) noexcept {
        MidiMessage m;
        const uint8_t status = data[0];
        if (status < 0x80 || status >= 0xF0) return m;
        m.channel = status & 0x0F;
        m.data1 = data[1] & 0x7F;
        m.data2 = data[2] & 0x7F;
        switch (status & 0xF0) {
        case 0x80: m.kind = Kind::NoteOff; break;
        case 0x90: m.kind = m.data2 == 0 ? Kind::NoteOff : Kind::NoteOn; break;
        case 0xA0: m.kind = Kind::PolyPressure; break;
        case 0xB0: m.kind = Kind::ControlChange; break;
        case 0xC0: m.kind = Kind::ProgramChange; break;
        case 0xD0: m.kind = Kind::ChannelPressure; break;
        case 0xE0:
            m.kind = Kind::PitchBend;
            m.pitchBend = int(m.data1 | (m.data2 << 7)) - 8192;
            break;
        }
        return m;
    }
};

constexpr uint8_t kCcModWheel = 1;
constexpr uint8_t kCcSustain = 64;
constexpr uint8_t kCcAllSoundOff = 120;
constexpr uint8_t kCcResetControllers = 121;
constexpr uint8_t kCcAllNotesOff = 123;

} // namespace segue::sdk
