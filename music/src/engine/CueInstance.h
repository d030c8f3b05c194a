#pragma once
// CueInstance: one scheduled pass of a cue (or of a stinger's cue): its clock anchored at its sync frame,
// the voices of its audio stems, the MIDI playbacks of its MIDI stems, and where it enters, exits and ends.
//
// Threads: [control] only.
#include "segue/music/MusicEngine.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::music::engine {

// An audio stem's voice and the gain last sent to it.
struct StemVoice {
    VoiceHandle voice;
    int stem;
    double targetDb;
    int64_t startFrame; // gain changes before it are sent at it (the voice does not exist before)
};

struct CueInstance {
    int cue = -1; // -1: silence (after a stop or when nothing is left to play)
    MusicClock clock;
    double startBeat = 0.0;
    int64_t syncFrame = 0;       // becomes current here
    int64_t firstVoiceFrame = 0; // its first voice starts here (pickups start before syncFrame)
    int64_t exitFrame = 0;
    int64_t endFrame = 0;  // its audio ends
    int64_t cutFrame = -1; // a transition leaves it here (fades already issued)
    int repeatsLeft = 1;   // -1 = forever
    std::vector<StemVoice> stems;
    std::string transitionFrom;
    double nextBeat = 0.0; // the next whole beat to report
    size_t nextMarker = 0;
    std::vector<uint32_t> midi; // its MIDI stems' playbacks (ids in MidiPlayer)
};

// Every voice issued and not yet over (a stop fades what still sounds).
struct LiveVoice {
    VoiceHandle voice;
    int64_t startFrame;
    int64_t endFrame;
};

// How a cue instance starts (see CueTimeline::makeInstance).
struct CueStart {
    int cue = -1;
    int64_t syncFrame = 0;
    double startBeat = 0.0;
    bool pickup = false;
    int64_t earliest = 0;
    int64_t fadeStart = 0;
    Fade fade{};
    BusHandle busOverride{};
    double extraGainDb = 0.0;
    bool isStinger = false;
};

} // namespace segue::music::engine
