#pragma once
// Ramp: a parameter that moves linearly from one value to another over a number of frames.
// The value at step k is computed in closed form (from + (to - from) * k / length), never accumulated,
// so a ramp gives the same values whichever way the frames are split into blocks.

#include <cstdint>

namespace segue::detail {

struct Ramp {
    double from = 0.0;
    double to = 0.0;
    int64_t length = 0; // frames; 0 = settled at `to`
    int64_t position = 0;

    static Ramp settled(double value) noexcept { return Ramp{value, value, 0, 0}; }

    bool moving() const noexcept { return position < length; }
    double value() const noexcept {
        return moving() ? from + (to - from) * (double(position) / double(length)) : to;
    }
    double valueAt(int64_t offset) const noexcept {
        const int64_t k = position + offset;
        return k < length ? from + (to - from) * (double(k) / double(length)) : to;
    }
    void advance(int64_t frames) noexcept {
        position += frames;
        if (position >= length) { position = length = 0; from = to; }
    }
    // Starts moving from the current value to `target` over `frames` (0 = jump).
    void retarget(double target, int64_t frames) noexcept {
        const double current = value();
        if (frames <= 0) { *this = settled(target); return; }
        from = current;
        to = target;
        length = frames;
        position = 0;
    }
    // Frames until the ramp settles.
    int64_t remaining() const noexcept { return moving() ? length - position : 0; }
};

} // namespace segue::detail
