// Validator test "midi": inconsistent and dense note events.
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

void testMidi(Context& c) {
    Harness h(c.path, c.id);
    h.activate(48000.0, 1024);
    std::uniform_int_distribution<int> byte(0, 255), data(0, 127), kind(0, 11), frameOf(0, 1023), ch(0, 15);
    OutputCheck check;
    const int blocks = 40 + 20 * c.strictness;
    for (int b = 0; b < blocks; ++b) {
        const uint32_t frames = randomBlock(c.random, 1024);
        std::uniform_int_distribution<int> frameIn(0, int(frames) - 1);
        fillInput(h, Signal::Noise, frames, c.random);
        EventList events;
        for (int e = 0; e < 8; ++e) {
            const uint32_t f = uint32_t(frameIn(c.random));
            const uint8_t chan = uint8_t(ch(c.random));
            switch (kind(c.random)) {
            case 0:
                events.midi(f, 0x80 | chan, uint8_t(data(c.random)), 0);
                break; // note-off, maybe without note-on
            case 1:
            case 2:
                events.midi(f, 0x90 | chan, uint8_t(data(c.random)), uint8_t(data(c.random)));
                break; // note-on (velocity 0 = off)
            case 3:
                events.midi(f, 0x90 | chan, 60, 100);
                events.midi(f, 0x90 | chan, 60, 100);
                break; // the same note twice
            case 4:
                events.midi(f, 0xB0 | chan, 64, uint8_t(data(c.random) >= 64 ? 127 : 0));
                break; // sustain
            case 5:
                events.midi(f, 0xB0 | chan, uint8_t(data(c.random)), uint8_t(data(c.random)));
                break;
            case 6:
                events.midi(f, 0xE0 | chan, uint8_t(data(c.random)), uint8_t(byte(c.random) & 1 ? 127 : 0));
                break;
            case 7:
                events.midi(f, 0xC0 | chan, uint8_t(data(c.random)), 0);
                break;
            case 8:
                events.midi(f, 0xA0 | chan, uint8_t(data(c.random)), uint8_t(data(c.random)));
                break;
            case 9:
                events.midi(f, 0xD0 | chan, uint8_t(data(c.random)), 0);
                break;
            case 10:
                events.midi(f, uint8_t(byte(c.random)), uint8_t(byte(c.random)), uint8_t(byte(c.random)));
                break; // garbage
            default:
                events.midi(f, 0xB0 | chan, 123, 0);
                break; // all notes off
            }
        }
        events.sort();
        h.process(frames, events, false);
        for (auto& o : h.out())
            check.add(o.data(), frames);
    }
    check.require("random MIDI");
    // All sound off on every channel, then silence: an instrument must fall silent at once.
    EventList off;
    for (int chan = 0; chan < 16; ++chan) {
        off.midi(0, uint8_t(0xB0 | chan), 64, 0);
        off.midi(0, uint8_t(0xB0 | chan), 123, 0);
        off.midi(0, uint8_t(0xB0 | chan), 120, 0);
    }
    fillInput(h, Signal::Silence, 1024, c.random);
    h.process(1024, off, true);
    if (h.instrument()) {
        EventList none;
        for (int b = 0; b < 4; ++b)
            h.process(1024, none, true);
        float peak = 0.0f;
        for (auto& o : h.out())
            for (uint32_t i = 0; i < 1024; ++i)
                peak = std::max(peak, std::fabs(o[i]));
        if (peak > 1e-5f)
            fail("still sounding (peak " + fmt(20 * std::log10(peak)) +
                 " dBFS) 85 ms after all sound off (CC 120)");
    }
}
} // namespace segue::plugins::validator
