#pragma once
// Parameter smoothing for the C++ helper layer. Header-only, [audio] (owned by one instance).
//
// LinearSmoother reaches its target exactly after a fixed number of frames (deterministic, block-size
// independent); OnePoleSmoother follows exponentially (for values modulated continuously).

#include <cmath>
#include <cstdint>

namespace segue::sdk {

class LinearSmoother {
public:
    // [main] in activate: the ramp length.
    void setLength(double sampleRate, double seconds) noexcept {
        m_length = int64_t(std::llround(sampleRate * seconds));
        if (m_length < 1) m_length = 1;
    }
    void setTarget(double target) noexcept {
        if (target == m_target) return;
        m_target = target;
        m_remaining = m_length;
        m_step = (m_target - m_current) / double(m_length);
    }
    void snap() noexcept {
        m_current = m_target;
        m_remaining = 0;
    }
    double next() noexcept {
        if (m_remaining > 0) {
            --m_remaining;
            m_current = m_remaining == 0 ? m_target : m_current + m_step;
        }
        return m_current;
    }
    // Advances `frames` at once (when the value is not needed per frame).
    double skip(int64_t frames) noexcept {
        if (frames >= m_remaining) snap();
        else m_current += m_step * double(frames), m_remaining -= frames;
        return m_current;
    }
    double current() const noexcept { return m_current; }
    double target() const noexcept { return m_target; }
    bool settled() const noexcept { return m_remaining == 0; }

private:
    double m_current = 0.0, m_target = 0.0, m_step = 0.0;
    int64_t m_remaining = 0, m_length = 1;
};

class OnePoleSmoother {
public:
    void setTime(double sampleRate, double seconds) noexcept {
        m_coefficient = seconds <= 0.0 ? 0.0 : std::exp(-1.0 / (seconds * sampleRate));
    }
    void setTarget(double target) noexcept { m_target = target; }
    void snap() noexcept { m_current = m_target; }
    double next() noexcept {
        m_current = m_target + (m_current - m_target) * m_coefficient;
        if (std::fabs(m_current - m_target) < 1e-12) m_current = m_target;
        return m_current;
    }
    double current() const noexcept { return m_current; }
    bool settled() const noexcept { return m_current == m_target; }

private:
    double m_current = 0.0, m_target = 0.0, m_coefficient = 0.0;
};

} // namespace segue::sdk
