#pragma once
// The command protocol from the control thread to the audio thread: one plain struct per kind, in a
// tagged union. Every field is in the unit its name says (dB is converted to linear on the control side),
// so no field changes meaning with the kind. Plain data: the queue copies them.

#include "segue/core/Interpolation.h"
#include "segue/core/Node.h"
#include "segue/core/Types.h"
#include "segue/core/spatial/Vec3.h"

#include <cstdint>
#include <variant>

namespace segue {
struct Voice3D;
}

namespace segue::detail {

struct SoundData;

struct StartVoice {
    uint32_t voiceId;
    const SoundData* sound;
    int32_t streamSlot; // -1 for in-memory sounds
    uint32_t streamGeneration;
    uint32_t bus; // BusHandle id (slot and generation)
    double gainLinear;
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
    // A 3D voice's description, or null for a 2D voice. It lives in the voice's VoiceRecord on the control
    // side until the voice's end record arrives; the audio thread reads it once, when the start applies.
    const Voice3D* spatial;
};

struct StopVoice {
    uint32_t voiceId;
    int64_t fadeFrames;
    FadeCurve curve;
};

struct StopAll {
    int64_t fadeFrames;
    FadeCurve curve;
};

// Stops the voices of one group and cancels the group's starts still waiting for their frame.
struct StopGroup {
    uint32_t group;
    int64_t fadeFrames;
    FadeCurve curve;
};

struct VoiceGain {
    uint32_t voiceId;
    double gainLinear;
    int64_t rampFrames; // -1 = the engine's smoothing time
};

struct VoicePan {
    uint32_t voiceId;
    double pan; // -1 .. +1
    int64_t rampFrames;
};

struct VoicePitch {
    uint32_t voiceId;
    double semitones;
    int64_t rampFrames;
};

// A 3D voice's emitter moves (Engine::setVoiceEmitter). Vectors checked on the control side.
struct VoiceEmitter {
    uint32_t voiceId;
    spatial::Vec3 position;  // metres
    spatial::Vec3 velocity;  // metres per second
    spatial::Vec3 direction; // unit or zero
};

struct VoiceOcclusion {
    uint32_t voiceId;
    double occlusion;   // 0 .. 1
    double obstruction; // 0 .. 1
    int64_t rampFrames; // -1 = the engine's smoothing time
};

// A listener moves and turns (Engine::setListener).
struct ListenerMotion {
    int32_t index; // 0 .. kMaxListeners - 1
    spatial::Vec3 position;
    spatial::Vec3 velocity;
    spatial::Vec3 forward; // unit
    spatial::Vec3 right;   // unit, forward x up
};

struct ListenerEnable {
    int32_t index;
    bool enabled;
};

struct BusGain {
    uint32_t bus; // BusHandle id: ignored when the slot now holds another bus
    double gainLinear;
    int64_t rampFrames;
};

// A send's level (Engine::setSendGain): ramps per sample like a bus gain.
struct SendGain {
    uint32_t bus;    // BusHandle id of the send's source
    uint32_t target; // BusHandle id of its target
    double gainLinear;
    int64_t rampFrames;
};

struct BusMute {
    uint32_t bus;
    bool muted;
};

struct BusSolo {
    uint32_t bus;
    bool soloed;
};

struct InsertEvent {
    uint32_t bus;
    int32_t insertIndex;
    segue::NodeEvent event;
};

using CommandBody = std::variant<StartVoice, StopVoice, StopAll, StopGroup, VoiceGain, VoicePan, VoicePitch,
                                 VoiceEmitter, VoiceOcclusion, ListenerMotion, ListenerEnable, BusGain,
                                 SendGain, BusMute, BusSolo, InsertEvent>;

struct Command {
    int64_t frame = -1;    // target engine frame; -1 = at the start of the next block
    uint64_t sequence = 0; // issue order, breaks ties between commands at one frame
    uint32_t group = 0;    // the voice group of a StartVoice (0 = none)
    CommandBody body;
};

// A command of `body` for engine frame `frame` (-1 = the next block); send() numbers it.
inline Command makeCommand(const CommandBody& body, int64_t frame) {
    Command c{};
    c.frame = frame;
    c.body = body;
    return c;
}

} // namespace segue::detail
