#pragma once
// The voices as the control thread knows them (EngineVoices.cpp): ids, groups, the frame origin of the
// scene being dispatched, and the stream slots a voice holds. A voice is tracked here from play() until
// its end record arrives (VoiceEndRecord: lossless), and on the audio thread by its VoicePool slot.

#include "segue/core/Engine.h"

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

namespace segue::detail {

// A voice as the control thread knows it, from play() until its end record arrives.
struct VoiceRecord {
    uint32_t soundId = 0;
    int32_t streamSlot = -1;
    uint32_t group = 0;
    bool waiting = false; // its sound is still loading: the play waits in deferredPlays
    // A 3D voice's description. Its start command points here (the map's nodes do not move), so it stays
    // until the end record arrives.
    std::optional<Voice3D> spatial;
};

struct VoiceRegistry {
    std::unordered_map<uint32_t, VoiceRecord> liveVoices;
    std::unordered_map<uint32_t, int> groupVoiceCounts; // live voices by group
    uint32_t nextVoiceId = 1;
    uint32_t nextGroupId = 1;
    uint32_t defaultGroup = 0;
    int64_t frameOrigin = 0; // added to explicit command frames (setFrameOrigin)
};

// Stream slots as the control thread hands them out.
struct StreamSlotTable {
    explicit StreamSlotTable(int streamCapacity);
    std::vector<int> freeStreamSlots;
    std::vector<int> closingStreamSlots; // closed, until the loader has released them
    std::vector<uint32_t> streamGenerations;
};

} // namespace segue::detail
