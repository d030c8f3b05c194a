#pragma once
// Small value types shared by the engine's API: handles, fades, units.

#include <cmath>
#include <cstdint>

namespace segue {

// Handles are ids that are never reused while the thing they name is alive (0 is never issued). Sound
// and voice ids count up (voice ids skip live ids when they wrap at 2^32); a bus id carries its slot and
// the slot's generation, so a destroyed bus's handle never reaches the bus that takes the slot next. A
// stale or unknown handle is a harmless no-op everywhere.
struct SoundHandle {
    uint32_t id = 0;
    bool valid() const { return id != 0; }
    friend bool operator==(SoundHandle, SoundHandle) = default;
};
struct VoiceHandle {
    uint32_t id = 0;
    bool valid() const { return id != 0; }
    friend bool operator==(VoiceHandle, VoiceHandle) = default;
};
struct BusHandle {
    uint32_t id = 0; // (generation << 16) | (slot + 1); the master bus is id 1
    bool valid() const { return id != 0; }
    friend bool operator==(BusHandle, BusHandle) = default;
};
// A set of voices that end together: the voices of one scene instance. Stopping a group stops its
// voices and cancels its starts that still wait for their frame, and nothing else.
struct VoiceGroup {
    uint32_t id = 0; // 0 = no group
    bool valid() const { return id != 0; }
    friend bool operator==(VoiceGroup, VoiceGroup) = default;
};

enum class FadeCurve : uint8_t {
    Linear,      // gain moves linearly
    EqualPower,  // quarter sine: a fade-out summed with its mirrored fade-in keeps constant power
    SCurve,      // raised cosine: slow at both ends
    Exponential, // linear in dB, from -80 dB to full scale
};

struct Fade {
    int64_t frames = 0; // 0 = no fade
    FadeCurve curve = FadeCurve::Linear;
};

// [any] The gain of a fade-in of `curve` at progress x in [0, 1] (a fade-out uses 1 - x).
double fadeGain(FadeCurve curve, double x) noexcept;

// [any] Unit conversions.
inline double dbToLinear(double gainDb) {
    return gainDb <= -300.0 ? 0.0 : std::pow(10.0, gainDb / 20.0);
}
inline double linearToDb(double gainLinear) {
    return gainLinear <= 1e-15 ? -300.0 : 20.0 * std::log10(gainLinear);
}
inline double semitonesToRatio(double semitones) {
    return std::exp2(semitones / 12.0);
}

enum class LoopMode : uint8_t { Once, Loop };
enum class StreamMode : uint8_t {
    Auto,   // stream when longer than EngineConfig::streamThresholdFrames
    Memory, // decode whole
    Stream, // stream from disk through the loader thread
};

// Whom to take a slot from when every voice slot plays.
enum class StealPolicy : uint8_t { Oldest, Quietest, LowestPriority, Reject };

// What a voice does while it is virtual (too quiet to hear, or beyond the budget of mixed voices).
enum class VirtualMode : uint8_t {
    KeepTime, // keep advancing exactly; resume on the right frame when audible again
    Restart,  // resume from its start offset when audible again
    Stop,     // end when it turns virtual
};

// Whether render() runs against a real-time deadline (streams that starve play silence) or offline
// (the driver waits for streams before each block, so renders are deterministic).
enum class RenderMode : uint8_t { RealTime, Offline };

} // namespace segue
