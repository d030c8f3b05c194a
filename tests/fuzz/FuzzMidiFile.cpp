// Fuzz target: Standard MIDI Files (music cues). Any bytes give a file of valid channel messages sorted
// by tick, or an error naming the file and the byte offset; never a crash, hang or sanitizer report.
#include "segue/music/midi/MidiFile.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto file = segue::music::midi::parseMidiFile(data, size, "/fuzz/cue.mid");
    if (!file) {
        const std::string& message = file.error().message;
        if (message.find("/fuzz/cue.mid") == std::string::npos) __builtin_trap();
        return 0;
    }
    if (file->ticksPerQuarter <= 0) __builtin_trap();
    int64_t lastTick = 0;
    for (const auto& e : file->events) {
        if (e.tick < lastTick) __builtin_trap(); // merged by tick
        lastTick = e.tick;
        if (e.bytes[0] < 0x80 || e.bytes[0] > 0xEF || e.bytes[1] > 0x7F || e.bytes[2] > 0x7F)
            __builtin_trap();
        if (e.size != 2 && e.size != 3) __builtin_trap();
    }
    for (const auto& t : file->tempi)
        if (t.microsPerQuarter == 0) __builtin_trap();
    return 0;
}
