#pragma once
// Commands from the control thread to the audio thread. Plain data: the queue copies them.

#include "segue/core/Interpolation.h"
#include "segue/core/Node.h"
#include "segue/core/Types.h"

#include <cstdint>

namespace segue::detail {

struct SoundData;

enum class CommandType : uint8_t {
    StartVoice,
    StopVoice,
    StopAll,
    VoiceGain,
    VoicePan,
    VoicePitch,
    BusGain,
    BusMute,
    BusSolo,
    NodeEvent,
};

struct StartVoiceArgs {
    const SoundData* sound;
    int32_t streamSlot; // -1 for in-memory sounds
    uint32_t streamGeneration;
    uint32_t busIndex;
    float gainDb;
    float pan;
    double pitchSemitones;
    double pitchRatio;
    int64_t loopStart;
    int64_t loopEnd;
    int64_t offsetFrames;
    int64_t fadeInFrames;
    FadeCurve fadeInCurve;
    LoopMode loop;
    InterpolationTier tier;
    int32_t priority;
    VirtualMode whenVirtual;
};

struct Command {
    CommandType type;
    int64_t frame;    // target engine frame; -1 = at the start of the next block
    uint64_t sequence; // issue order, breaks ties between commands at one frame
    uint32_t voiceId;
    // Only the member that matches `type` is meaningful (a struct, not a union: NodeEvent has defaults).
    StartVoiceArgs start;
    struct {
        int64_t fadeFrames;
        FadeCurve curve;
    } stop;
    struct {
        double value;
        int64_t rampFrames;
    } param; // VoiceGain (linear), VoicePan, VoicePitch (semitones), BusGain (linear), BusMute/BusSolo (0/1)
    struct {
        uint32_t busIndex;
        int32_t insertIndex;
        segue::NodeEvent event;
    } node;
    uint32_t busIndex; // Bus* commands
};

} // namespace segue::detail
