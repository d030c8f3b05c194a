// MusicSetup: the score resolved against the scene's sounds and buses, and music lengths in frames.
//
// Threads: [control] only.
#include "engine/MusicSetup.h"

#include <algorithm>
#include <cmath>

namespace segue::music::engine {

Result<MusicSetup> MusicSetup::build(std::shared_ptr<const Score> score, const MusicEngineConfig& config,
                                     const std::map<std::string, MusicSound>& sounds,
                                     const std::map<std::string, BusHandle>& buses, MusicOutput& output) {
    MusicSetup setup;
    setup.score = score;
    setup.config = config;
    setup.out = &output;
    setup.lookaheadFrames = int64_t(std::llround(config.lookaheadSeconds * config.sampleRate));
    setup.tickFrames = std::max(1, config.sampleRate / 100);
    auto busOf = [&](const std::string& id) -> BusHandle {
        const auto it = buses.find(id.empty() ? "master" : id);
        return it == buses.end() ? BusHandle{} : it->second;
    };
    for (const Cue& cue : score->cues) {
        std::vector<MusicSound> stemSounds;
        std::vector<BusHandle> stemBuses;
        std::vector<int> stemInserts;
        for (const Stem& stem : cue.stems) {
            stemInserts.push_back(stem.instrument.insert);
            if (stem.midi) { // no sound: its events go to the instrument
                stemSounds.push_back(MusicSound{});
                stemBuses.push_back(busOf(stem.instrument.bus));
                continue;
            }
            const auto it = sounds.find(stem.sound);
            if (it == sounds.end())
                return makeError(ErrorCode::NotFound,
                                 "music engine: cue '" + cue.id + "': unknown sound '" + stem.sound + "'");
            stemSounds.push_back(it->second);
            stemBuses.push_back(busOf(stem.bus.empty() ? score->bus : stem.bus));
        }
        setup.stemSounds.push_back(stemSounds);
        setup.stemBuses.push_back(stemBuses);
        setup.stemInserts.push_back(stemInserts);
        // The pickup rule (docs/music.md, "Cues"): a file that starts at frame 0 has its entry marker on
        // the frame the rounding rule gives beat 0 of a clock whose beat -pickup is frame 0, ceil(x - 1e-6)
        // for an exact pickup of x frames. That many frames of pickup play before the sync frame, so the
        // file's first sample plays and its entry marker lands on the sync frame.
        const MusicClock fileClock(cue.tempo, cue.meter, config.sampleRate, 0, -cue.pickupBeats);
        setup.pickupFrames.push_back(fileClock.frameOfBeat(0.0));
    }
    for (const Stinger& s : score->stingers)
        setup.stingerBuses.push_back(busOf(s.bus.empty() ? score->stingerBus : s.bus));
    for (size_t i = 0; i < score->cues.size(); ++i) {
        bool isStinger = false;
        for (const Stinger& s : score->stingers)
            isStinger = isStinger || s.cue == int(i);
        if (!isStinger) setup.maxPickupFrames = std::max(setup.maxPickupFrames, setup.pickupFrames[i]);
    }
    return setup;
}

int64_t MusicSetup::lengthFrames(const MusicClock& clock, int64_t at, const MusicLength& length) const {
    const double value = std::max(0.0, length.value);
    switch (length.unit) {
    case LengthUnit::Seconds:
        return int64_t(std::llround(value * rate()));
    case LengthUnit::Beats:
        return clock.framesForBeats(at, value);
    case LengthUnit::Bars:
        return clock.framesForBeats(at, value * clock.meter().positionAtBeat(clock.beatAt(at)).beatsPerBar);
    }
    return 0;
}

int64_t MusicSetup::offsetFrames(const MusicClock& clock, int64_t at, const MusicLength& length) const {
    if (length.unit == LengthUnit::Seconds) return int64_t(std::llround(length.value * rate()));
    double beats = length.value;
    if (length.unit == LengthUnit::Bars) beats *= clock.meter().positionAtBeat(clock.beatAt(at)).beatsPerBar;
    return clock.frameOfBeat(clock.beatAt(at) + beats) - at;
}

} // namespace segue::music::engine
