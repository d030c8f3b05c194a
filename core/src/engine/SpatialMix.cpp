// Engine: one chunk of a 3D voice into its bus ([audio], noexcept): the source mixed down to mono, the
// voice's envelope, the direct-path one-pole low-pass, and one gain per output channel, each coefficient
// and gain ramped per sample between the grid points of SpatialVoices.cpp (closed form in the frame, so
// the output does not depend on how the chunk was cut). Binaural output: one gain, then the voice's
// BinauralRenderer instead of a gain per channel.
#include "EngineImpl.h"

#include <cmath>

namespace segue {

using namespace detail;

void Engine::Impl::mixSpatial(VoiceSlot& v, int slot, int64_t now, float* bus, int offset, int64_t frames,
                              const float* env, float g, bool stereoSource) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    const size_t stride = size_t(config.blockFrames);
    float* x = mixer.scratchLeft.data();
    // The source, mono (a stereo source's two channels averaged), times the voice's envelope.
    if (stereoSource) {
        const float* right = mixer.scratchRight.data();
        for (int64_t i = 0; i < frames; ++i)
            x[i] = (x[i] + right[i]) * 0.5f;
    }
    if (env != nullptr) {
        for (int64_t i = 0; i < frames; ++i)
            x[i] *= env[i];
    } else {
        for (int64_t i = 0; i < frames; ++i)
            x[i] *= g;
    }
    // Frames since the ramps began: the ramps are evaluated at (k0 + i), whatever the chunk.
    const float k0 = float(now - s.fromFrame);
    // The direct path's low-pass, y += a (x - y), a ramped per sample. Open (a = 1 at both ends): the
    // signal passes untouched and the state follows it.
    if (s.lowpassFrom < 1.0f || s.lowpassTo < 1.0f) {
        float y = s.lowpassState;
        for (int64_t i = 0; i < frames; ++i) {
            const float a = s.lowpassFrom + s.lowpassSlope * (k0 + float(i));
            y += a * (x[i] - y);
            x[i] = y;
        }
        s.lowpassState = std::fabs(y) < 1e-15f ? 0.0f : y; // no denormal, whatever the thread's flags
    } else {
        s.lowpassState = x[frames - 1];
    }
    if (!virtuals.virtualEnabled) v.audibility = g * float(s.attenuationTo);
    if (spatial.binaural) {
        // One gain (the attenuation, the same on both channels), then the voice's renderer adds both ears.
        const float from = s.gainFrom[0], slope = s.gainSlope[0];
        for (int64_t i = 0; i < frames; ++i)
            x[i] *= from + slope * (k0 + float(i));
        spatial.renderers[size_t(slot)].render(x, bus + size_t(offset), bus + stride + size_t(offset),
                                               int(frames));
        return;
    }
    for (int c = 0; c < spatial.layout->channels; ++c) {
        const float from = s.gainFrom[c], slope = s.gainSlope[c];
        if (from == 0.0f && slope == 0.0f) continue; // the LFE, a speaker the source is not near
        float* out = bus + size_t(c) * stride + size_t(offset);
        if (slope == 0.0f) {
            for (int64_t i = 0; i < frames; ++i)
                out[i] += x[i] * from;
        } else {
            for (int64_t i = 0; i < frames; ++i)
                out[i] += x[i] * (from + slope * (k0 + float(i)));
        }
    }
}

} // namespace segue
