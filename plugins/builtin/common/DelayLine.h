#pragma once
// DelayLine: a circular buffer allocated on [main] (activate) and read at a fractional delay on [audio].
// Shared by the delay and the chorus. Reads at an integral delay return the written sample exactly.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace segue::builtin {

class DelayLine {
public:
    // [main] Room for delays up to maxDelayFrames (plus the interpolator's neighbours).
    void allocate(size_t maxDelayFrames) {
        m_buffer.assign(maxDelayFrames + 4, 0.0f);
        m_write = 0;
    }
    void clear() noexcept {
        std::fill(m_buffer.begin(), m_buffer.end(), 0.0f);
        m_write = 0;
    }
    size_t maxDelayFrames() const noexcept { return m_buffer.size() - 4; }

    // [audio] Appends one sample (call after the reads of this frame).
    void write(float x) noexcept {
        m_buffer[m_write] = x;
        if (++m_write == m_buffer.size()) m_write = 0;
    }
    // [audio] The sample written `frames` writes ago (1 = the last one), linear interpolation between
    // the two neighbours of a fractional delay. frames is clamped to [1, maxDelayFrames].
    double readLinear(double frames) const noexcept {
        frames = std::clamp(frames, 1.0, double(maxDelayFrames()));
        const double whole = std::floor(frames);
        const double fraction = frames - whole;
        const double a = at(size_t(whole));
        if (fraction == 0.0) return a;
        return a + fraction * (at(size_t(whole) + 1) - a);
    }
    // [audio] Cubic Hermite (Catmull-Rom) interpolation; frames clamped to [2, maxDelayFrames - 1].
    double readCubic(double frames) const noexcept {
        frames = std::clamp(frames, 2.0, double(maxDelayFrames() - 1));
        const double whole = std::floor(frames);
        const double t = frames - whole;
        const size_t n = size_t(whole);
        const double y0 = at(n - 1), y1 = at(n), y2 = at(n + 1), y3 = at(n + 2);
        const double c1 = 0.5 * (y2 - y0);
        const double c2 = y0 - 2.5 * y1 + 2.0 * y2 - 0.5 * y3;
        const double c3 = 0.5 * (y3 - y0) + 1.5 * (y1 - y2);
        return ((c3 * t + c2) * t + c1) * t + y1;
    }

private:
    double at(size_t framesAgo) const noexcept {
        // framesAgo <= size: one conditional instead of a division.
        return m_buffer[m_write >= framesAgo ? m_write - framesAgo : m_write + m_buffer.size() - framesAgo];
    }
    std::vector<float> m_buffer;
    size_t m_write = 0;
};

} // namespace segue::builtin
