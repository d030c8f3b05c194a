#pragma once
// LatencyLine: a delay of whole frames that lines up parallel paths of the mixer graph (latency
// compensation; see RenderPlan.h for where lines sit and docs/architecture.md for the rule).
//
// Ownership: created on the control thread when a plan is built, processed on the audio thread only
// while a plan holding it is current. The next plan takes over the same line (contents and all) when its
// edge and delay are unchanged, so a plan swap does not drop the audio in flight; only one plan is
// current at a time, so the line is never used by two threads at once. Freed on the control thread with
// the last plan holding it.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace segue::detail {

class LatencyLine {
public:
    // [control] delayFrames >= 1.
    LatencyLine(int delayFrames, int channels)
        : m_delay(delayFrames), m_channels(channels), m_ring(size_t(delayFrames) * size_t(channels), 0.0f) {}

    int delayFrames() const noexcept { return m_delay; }

    // [audio] The line may still hold non-zero samples: silent input still has output to give.
    bool holdsSignal() const noexcept { return m_liveFrames > 0; }

    // [audio] Delays chans[c][0, frames) in place (planar, `channels` pointers, as constructed).
    void process(float* const* chans, int frames) noexcept {
        bool any = false;
        for (int c = 0; c < m_channels; ++c) {
            float* ring = m_ring.data() + size_t(c) * size_t(m_delay);
            float* x = chans[c];
            int pos = m_position;
            for (int k = 0; k < frames;) {
                const int n = std::min(frames - k, m_delay - pos);
                for (int i = 0; i < n; ++i) {
                    const float in = x[k + i];
                    any = any || in != 0.0f;
                    x[k + i] = ring[pos + i];
                    ring[pos + i] = in;
                }
                k += n;
                pos += n;
                if (pos == m_delay) pos = 0;
            }
        }
        m_position = int((int64_t(m_position) + frames) % m_delay);
        // A non-zero input sample stays inside for at most `delay` frames.
        m_liveFrames = any ? m_delay : std::max(0, m_liveFrames - frames);
    }

private:
    int m_delay;
    int m_channels;
    std::vector<float> m_ring; // planar, delay frames per channel
    int m_position = 0;
    int m_liveFrames = 0;
};

} // namespace segue::detail
