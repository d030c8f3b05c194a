// MidiClip: SMF events converted to the cue's beats (see MidiClip.h).
#include "segue/music/midi/MidiClip.h"

#include <algorithm>

namespace segue::music::midi {

namespace {
bool isNoteOff(const MidiClipEvent& e) {
    return (e.bytes[0] & 0xF0) == 0x80;
}
} // namespace

void MidiClip::finish() {
    std::stable_sort(events.begin(), events.end(), [](const MidiClipEvent& a, const MidiClipEvent& b) {
        if (a.beat != b.beat) return a.beat < b.beat;
        return isNoteOff(a) && !isNoteOff(b);
    });
    if (!events.empty()) endBeat = std::max(endBeat, events.back().beat);
}

MidiClip clipFromFile(const MidiFile& file, int beatUnit, double shiftBeats) {
    MidiClip clip;
    const double beatsPerTick = double(beatUnit) / (4.0 * double(file.ticksPerQuarter));
    clip.events.reserve(file.events.size());
    for (const MidiFileEvent& e : file.events) {
        MidiClipEvent c;
        c.beat = double(e.tick) * beatsPerTick + shiftBeats;
        std::copy(e.bytes, e.bytes + 3, c.bytes);
        clip.events.push_back(c);
    }
    clip.endBeat = double(file.endTick) * beatsPerTick + shiftBeats;
    clip.finish();
    return clip;
}

bool tempoFromFile(const MidiFile& file, int beatUnit, double shiftBeats, TempoMap& out) {
    if (file.tempi.empty()) return false;
    const double beatsPerTick = double(beatUnit) / (4.0 * double(file.ticksPerQuarter));
    auto bpmOf = [&](uint32_t micros) {
        return std::clamp(60e6 / double(micros) * double(beatUnit) / 4.0, 1.0, 1000.0);
    };
    std::vector<TempoPoint> points;
    // The tempo in effect at beat 0: the last change at or before it (120 bpm quarter notes before any).
    double first = bpmOf(500000);
    size_t i = 0;
    for (; i < file.tempi.size() && double(file.tempi[i].tick) * beatsPerTick + shiftBeats <= 1e-12; ++i)
        first = bpmOf(file.tempi[i].microsPerQuarter);
    points.push_back(TempoPoint{0.0, first});
    for (; i < file.tempi.size(); ++i) {
        const double beat = double(file.tempi[i].tick) * beatsPerTick + shiftBeats;
        const double bpm = bpmOf(file.tempi[i].microsPerQuarter);
        if (beat <= points.back().beat) { // two changes on one tick: the later wins
            points.back().bpm = bpm;
            continue;
        }
        if (bpm == points.back().bpm) continue;
        points.push_back(TempoPoint{beat, bpm});
    }
    auto map = TempoMap::create(points);
    if (!map) return false;
    out = *map;
    return true;
}

} // namespace segue::music::midi
