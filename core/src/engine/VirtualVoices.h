#pragma once
// The virtual-voice state, audio thread only (VirtualVoices.cpp): whether voices may turn virtual, the
// threshold and budget, and the scratch of the decisions taken on the grid of absolute frames.

#include "segue/core/EngineConfig.h"

#include <cstdint>
#include <vector>

namespace segue::detail {

// Virtual-voice decisions are taken every kVirtualGridFrames absolute frames; a voice pushed out by the
// real-voice budget fades over kVirtualFadeFrames first (and back in when it returns).
constexpr int64_t kVirtualGridFrames = 128;
constexpr int64_t kVirtualFadeFrames = 64;

struct VirtualVoiceState {
    VirtualVoiceState(const EngineConfig& config, int physicalVoices);

    bool virtualEnabled = false;
    bool virtualDirty = false; // a gain or mute went up: decide again at this frame, not at the next grid
    bool virtualFullPending = false; // re-decide every voice, frozen ones too, at the next grid point
    float virtualThresholdLinear = 0.0f;
    int64_t nextFrozenDeadline = INT64_MAX;
    std::vector<int> budgetRanking;         // slots competing for the real-voice budget
    std::vector<double> busAudibilityCache; // by bus slot, at the last virtual-voice grid point
    int64_t virtualFramesThisBlock = 0;
    int virtualCount = 0;
};

} // namespace segue::detail
