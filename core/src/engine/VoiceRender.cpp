// Engine: one voice's inner loop, [audio]. A segment of output frames is cut into chunks at the points
// where something changes (the end of the sound, a loop wrap, the end of a fade, a pitch-ramp grid
// point, a 3D voice's grid point), each chunk is resampled (straight from the sound's memory when the
// kernel stays inside it, else from a gathered window), then enveloped, panned and added to the voice's
// bus. A 3D voice is panned by mixSpatial (SpatialMix.cpp) instead of the 2D pan law.
#include "EngineImpl.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace segue {

using namespace detail;

namespace {

void panGains(double pan, bool stereoSource, float& left, float& right) noexcept {
    const double theta = (std::clamp(pan, -1.0, 1.0) + 1.0) * std::numbers::pi / 4.0;
    double l = std::cos(theta), r = std::sin(theta);
    if (stereoSource) { // balance: unity at the centre
        l = std::min(1.0, l * std::numbers::sqrt2);
        r = std::min(1.0, r * std::numbers::sqrt2);
    }
    left = float(l);
    right = float(r);
}

} // namespace

bool Engine::Impl::renderVoice(VoiceSlot& v, int slot, int64_t segmentStart, int offset,
                               int frames) noexcept {
    const SoundData& sound = *v.sound;
    const int srcChannels = sound.channels;
    const bool stream = v.streamSlot >= 0;
    StreamSlot* ring = stream ? &streamSlots[size_t(v.streamSlot)] : nullptr;
    const size_t stride = size_t(config.blockFrames);
    // Voices whose bus was destroyed ended when the plan without it arrived (swapPlan).
    assert(block.plan->busIds[v.busIndex] == v.busId && "a voice plays only on its own bus");
    float* bus = touchBus(v.busIndex, block.currentBlockFrames);
    // A 2D voice plays on channel 0 (L, or mono's C) and channel 1 (R): the front pair of every layout.
    float* busRight = channels > 1 ? bus + stride + offset : nullptr;

    int done = 0;
    while (done < frames) {
        const int64_t now = segmentStart + done;
        int64_t n = frames - done;
        // A 3D voice that plays is evaluated on its grid (SpatialVoices.cpp); with doppler that sets the
        // step.
        const bool spatialLive = v.spatial && !v.isVirtual;
        if (spatialLive) n = std::min(n, prepareSpatial(v, slot, now));
        if (v.stepStale && !(v.spatial && spatial.voices[size_t(slot)].dopplerActive)) {
            // The step follows a pitch ramp on a grid of absolute frames, so where blocks begin and end
            // never changes it. It stays stale until the first grid frame after the ramp has settled.
            if (now % kPitchGridFrames == 0) {
                v.step = voiceStep(v);
                if (!v.pitchSemitones.moving()) v.stepStale = false;
            }
            n = std::min<int64_t>(n, kPitchGridFrames - (now % kPitchGridFrames));
        }
        const uint64_t step = v.step;

        // Where does the sound end (or wrap) for this voice?
        int64_t end = 0;
        if (stream) {
            end = ring->endFrame.load(std::memory_order_acquire);
        } else {
            end = v.loop == LoopMode::Loop ? v.loopEnd : sound.frames;
        }
        const int64_t untilEnd = framesBefore(v.position, step, end);
        if (untilEnd == 0) {
            if (v.loop == LoopMode::Loop && !stream) {
                const int64_t length = v.loopEnd - v.loopStart;
                v.position.frame = v.loopStart + (v.position.frame - v.loopStart) % length;
                v.wrapped = true;
                continue;
            }
            endVoice(slot, VoiceEndReason::Finished, now);
            return false;
        }
        n = std::min(n, untilEnd);
        if (v.state == VoiceState::Stopping) n = std::min(n, v.fadeOutFrames - v.fadeOutPosition);
        if (v.fadeInPosition < v.fadeInFrames) n = std::min(n, v.fadeInFrames - v.fadeInPosition);

        // Source window for the chunk.
        const KernelExtent extent = kernelExtent(v.tier, step);
        const int64_t maxChunk =
            int64_t((Wide)(mixer.windowFrames - extent.before - extent.after - 4) * kFixedOne / step);
        n = std::max<int64_t>(1, std::min(n, maxChunk));
        if (v.virtualGain.moving()) n = std::min(n, v.virtualGain.remaining());
        bool silent = v.isVirtual;
        if (spatialLive) {
            // A 3D voice whose first sound has not arrived yet (propagation delay) is silent until then.
            if (const int64_t before = spatialSilence(v, slot, step); before > 0) {
                n = std::min(n, before);
                silent = true;
                if (spatial.binaural) { // the renderer's crossfade counts these frames too: feed it silence
                    std::fill_n(mixer.scratchLeft.data(), n, 0.0f);
                    spatial.renderers[size_t(slot)].render(mixer.scratchLeft.data(), bus + offset + done,
                                                           bus + stride + offset + done, int(n));
                }
            }
        }
        if (silent) {
            // Virtual: the position advances exactly as if it played; nothing is read or mixed.
            v.position = advanced(v.position, step, n);
            if (stream)
                ring->readFrame.store(std::max<int64_t>(0, v.position.frame - kStreamHistoryFrames),
                                      std::memory_order_release);
            if (v.isVirtual) virtuals.virtualFramesThisBlock += n;
        } else {
            const SourcePosition last = advanced(v.position, step, n - 1);
            const int64_t first = v.position.frame - extent.before;
            const int64_t lastNeeded = last.frame + extent.after;

            const float* src = nullptr;
            SourcePosition local = v.position;
            bool direct = !stream;
            // Inside a loop the kernel must not read past the loop end, nor (once wrapped) before its start.
            if (direct && v.loop == LoopMode::Loop)
                direct = lastNeeded < v.loopEnd && (!v.wrapped || first >= v.loopStart);
            if (direct) {
                src = sound.frameZero();
            } else {
                // Gather [first, lastNeeded] into the window, mapping loop wraps and stream rings.
                const int64_t count = lastNeeded - first + 1;
                float* w = mixer.window.data();
                if (stream) {
                    const bool ready = ring->generation.load(std::memory_order_acquire) == v.streamGeneration;
                    const int64_t available = ready ? ring->writeFrame.load(std::memory_order_acquire) : 0;
                    const int64_t streamEnd = ring->endFrame.load(std::memory_order_acquire);
                    bool starved = !ready;
                    for (int64_t i = 0; i < count; ++i) {
                        const int64_t t = first + i;
                        float* dst = w + i * srcChannels;
                        if (t < 0 || t >= streamEnd || t >= available) {
                            if (t >= 0 && t < streamEnd && t >= available) starved = true;
                            for (int ch = 0; ch < srcChannels; ++ch)
                                dst[ch] = 0.0f;
                            continue;
                        }
                        const float* frame = ring->frameAt(t);
                        for (int ch = 0; ch < srcChannels; ++ch)
                            dst[ch] = frame[ch];
                    }
                    if (starved) streamStarvedFrames.fetch_add(n, std::memory_order_relaxed);
                } else {
                    const int64_t length = v.loopEnd - v.loopStart;
                    const float* base = sound.frameZero();
                    for (int64_t i = 0; i < count; ++i) {
                        int64_t f = first + i;
                        if (f >= v.loopEnd || (v.wrapped && f < v.loopStart)) {
                            const int64_t r = (f - v.loopStart) % length;
                            f = v.loopStart + (r < 0 ? r + length : r);
                        }
                        const float* frame = base + f * srcChannels; // guard zeros cover -kGuardFrames..-1
                        for (int ch = 0; ch < srcChannels; ++ch)
                            w[i * srcChannels + ch] = frame[ch];
                    }
                }
                src = w;
                local.frame = v.position.frame - first;
            }
            const int64_t base = src == mixer.window.data() ? first : 0;
            resample(v.tier, src, srcChannels, local, step, mixer.scratchLeft.data(),
                     mixer.scratchRight.data(), int(n));
            v.position = SourcePosition{local.frame + base, local.frac};
            if (stream)
                ring->readFrame.store(std::max<int64_t>(0, v.position.frame - kStreamHistoryFrames),
                                      std::memory_order_release);

            // Envelope: gain ramp * fade in * fade out.
            const bool fading = v.fadeInPosition < v.fadeInFrames || v.state == VoiceState::Stopping ||
                                v.virtualGain.moving();
            const bool constantGain = !v.gainLinear.moving() && !fading;
            float* env = mixer.envelope.data();
            float g = float(v.gainLinear.value());
            if (!constantGain) {
                for (int64_t i = 0; i < n; ++i) {
                    double e = v.gainLinear.valueAt(i);
                    if (v.fadeInPosition < v.fadeInFrames)
                        e *= fadeGain(v.fadeInCurve, double(v.fadeInPosition + i) / double(v.fadeInFrames));
                    if (v.state == VoiceState::Stopping)
                        e *= fadeGain(v.fadeOutCurve,
                                      1.0 - double(v.fadeOutPosition + i + 1) / double(v.fadeOutFrames));
                    if (v.virtualGain.moving()) e *= v.virtualGain.valueAt(i + 1);
                    env[i] = float(e);
                }
                g = env[n - 1];
            }
            if (!virtuals.virtualEnabled) v.audibility = g;
            const bool stereoSource = srcChannels > 1;
            float panLeft = 1.0f, panRight = 1.0f;
            if (!v.spatial && !v.pan.moving()) panGains(v.pan.value(), stereoSource, panLeft, panRight);

            float* dl = bus + offset + done;
            float* dr = busRight ? busRight + done : nullptr;
            const float* sl = mixer.scratchLeft.data();
            const float* sr = stereoSource ? mixer.scratchRight.data() : mixer.scratchLeft.data();
            if (v.spatial) {
                mixSpatial(v, slot, now, bus, offset + done, n, constantGain ? nullptr : env, g,
                           stereoSource);
            } else if (channels == 1) {
                const float scale = stereoSource ? 0.5f : 1.0f;
                for (int64_t i = 0; i < n; ++i) {
                    const float x = stereoSource ? (sl[i] + sr[i]) * scale : sl[i];
                    dl[i] += x * (constantGain ? g : env[i]);
                }
            } else if (constantGain && !v.pan.moving()) {
                const float gl = g * panLeft, gr = g * panRight;
                for (int64_t i = 0; i < n; ++i) {
                    dl[i] += sl[i] * gl;
                    dr[i] += sr[i] * gr;
                }
            } else {
                for (int64_t i = 0; i < n; ++i) {
                    if (v.pan.moving()) panGains(v.pan.valueAt(i), stereoSource, panLeft, panRight);
                    const float e = constantGain ? g : env[i];
                    dl[i] += sl[i] * (e * panLeft);
                    dr[i] += sr[i] * (e * panRight);
                }
            }
        }
        if (v.spatial) advanceSpatial(slot, step, n);
        v.gainLinear.advance(n);
        v.pan.advance(n);
        if (v.virtualGain.moving()) {
            v.virtualGain.advance(n);
            if (v.goingVirtual && !v.virtualGain.moving()) { // faded out for the budget: now virtual
                v.goingVirtual = false;
                v.isVirtual = true;
                if (v.spatial) spatialTurnedVirtual(v, slot);
                if (v.whenVirtual == VirtualMode::Stop) {
                    endVoice(slot, VoiceEndReason::Virtual, segmentStart + done + n);
                    return false;
                }
            }
        }
        v.pitchSemitones.advance(n);
        if (v.fadeInPosition < v.fadeInFrames) v.fadeInPosition += n;
        done += int(n);
        if (v.loop == LoopMode::Loop && !stream && v.position.frame >= v.loopEnd) {
            const int64_t length = v.loopEnd - v.loopStart;
            v.position.frame = v.loopStart + (v.position.frame - v.loopStart) % length;
            v.wrapped = true;
        }
        if (v.state == VoiceState::Stopping) {
            v.fadeOutPosition += n;
            if (v.fadeOutPosition >= v.fadeOutFrames) {
                endVoice(slot, v.stopReason, segmentStart + done);
                return false;
            }
        }
    }
    return true;
}

} // namespace segue
