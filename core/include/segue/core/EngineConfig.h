#pragma once

#include "segue/core/AudioFile.h"
#include "segue/core/Interpolation.h"
#include "segue/core/Types.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <cstdint>
#include <memory>
#include <optional>

namespace segue {

namespace spatial {
class Hrtf; // spatial/Hrtf.h
}

struct EngineConfig {
    int sampleRate = 48000; // 8000 .. 192000
    int blockFrames = 512;  // largest block render() processes at once: 1 .. 8192, any value
    int outputChannels = 2; // 1 .. 8: every bus carries this many channels
    // The speaker layout of the output and of every bus (docs/spatial.md), channels in SMPTE / WAV order.
    // Empty: mono for 1 output channel, stereo for 2. When set, outputChannels must be its channel count;
    // above 2 channels it is required. A 2D voice plays on channels 0 and 1 (L and R, the front pair of
    // every layout) with the stereo pan law, or on channel 0 of mono.
    std::optional<spatial::Layout> outputLayout;
    // Binaural output (docs/spatial.md, "Binaural in the engine"): when set, the output layout must be
    // stereo (left ear, right ear) and the Hrtf prepared for sampleRate (spatial::Hrtf::load with
    // HrtfConfig{.sampleRate = sampleRate}); every 3D voice is then rendered through its own
    // spatial::BinauralRenderer (one per voice slot, prepared by Engine::create) instead of VBAP. Distance
    // attenuation, the cone, occlusion and doppler are the same; spread is ignored. 2D voices are unchanged.
    // The engine shares the Hrtf (immutable) and keeps it alive while it exists.
    std::shared_ptr<const spatial::Hrtf> hrtf;
    int voiceCapacity = 256;                    // voice slots, preallocated
    int busCapacity = 64;                       // including master
    int streamCapacity = 16;                    // concurrent disk streams, each with its own ring buffer
    int streamRingFrames = 65536;               // ring size per stream
    int64_t streamThresholdFrames = 48000 * 20; // StreamMode::Auto streams sounds longer than this
    int commandQueueCapacity = 8192;            // commands in flight to the audio thread
    int commandOverflowCapacity = 65536;        // commands waiting on the control side when the queue is full
    int eventQueueCapacity = 8192;
    StealPolicy stealPolicy = StealPolicy::Oldest;
    int64_t stealFadeFrames = 96; // a stolen voice fades out over this many frames (2 ms at 48 kHz)
    InterpolationTier interpolation = InterpolationTier::Cubic;
    double gainSmoothingSeconds = 0.005; // unframed parameter changes ramp over this time
    RenderMode renderMode = RenderMode::RealTime;
    // Virtual voices: a voice whose audibility estimate (sound peak x voice gain and fades x bus gains
    // and mutes up to the master) is below this level is not mixed, only advanced. -inf disables.
    double virtualThresholdDb = -80.0;
    // At most this many voices are mixed (by priority, then audibility); the rest play virtually. 0 = no
    // budget.
    int realVoiceBudget = 0;
    // An insert that reports more latency is refused (latency compensation allocates a line per edge).
    double maxLatencySeconds = 2.0;
    AudioLimits limits{};
};

// [any] Checks ranges; the message names the field.
Result<void> validate(const EngineConfig& config);

// [any] The layout in effect: outputLayout, or mono / stereo by outputChannels.
spatial::Layout outputLayoutOf(const EngineConfig& config) noexcept;

} // namespace segue
