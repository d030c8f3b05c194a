#pragma once
// The arithmetic of game-parameter motions (docs/parameters.md, "How a set moves the targets"), shared by
// ParameterRunner (global parameters, snapshot envelopes) and VoiceParameterRunner (per-voice values).
// [control]; pure functions of their arguments.
#include "segue/core/Scene.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace segue::motion {

// A straight move of a value from `from` at frame `start` to `to` at frame `end` (end == start: a jump).
struct Motion {
    int64_t start = 0, end = 0;
    double from = 0.0, to = 0.0;
};

// The value at `frame` of a track that is `initial` before its first motion; `before`: just before
// `frame` (a jump at `frame` not made yet), the value a ramp that ends at `frame` must reach.
inline double valueAt(const std::vector<Motion>& motions, double initial, int64_t frame,
                      bool before = false) noexcept {
    const Motion* m = nullptr;
    for (const Motion& motion : motions) {
        if (motion.start > frame || (before && motion.start == frame)) break;
        m = &motion;
    }
    if (!m) return initial;
    if (frame >= m->end) return m->to;
    return m->from + (m->to - m->from) * double(frame - m->start) / double(m->end - m->start);
}

// The grid point a set asked for at `atFrame` starts at: the first multiple of kParameterGridFrames at or
// after it and after everything dispatched, so a set never falls inside a segment already sent.
inline int64_t startFrame(int64_t atFrame, int64_t earliest) noexcept {
    const int64_t frame = std::max(atFrame, earliest);
    return (frame + kParameterGridFrames - 1) / kParameterGridFrames * kParameterGridFrames;
}

// Replaces the motions from `frame` on with one from the value there to `value` at `perSecond` (0: a
// jump) and returns its length in frames, rounded up (a length within 1e-7 frames of a whole number is
// that number: 0.63466... / 4 per second at 48 kHz is 7,616 frames, not 7,617).
inline int64_t retarget(std::vector<Motion>& motions, double initial, int64_t frame, double value,
                        double perSecond, int sampleRate) {
    const double from = valueAt(motions, initial, frame);
    std::erase_if(motions, [&](const Motion& m) { return m.start >= frame; });
    int64_t frames = 0;
    if (perSecond > 0.0)
        frames = int64_t(std::ceil(std::fabs(value - from) / perSecond * double(sampleRate) - 1e-7));
    motions.push_back(Motion{frame, frame + frames, from, value});
    return frames;
}

// Whether a track rests at `value` from `frame` on: no motion in progress or to come, and there already.
inline bool restsAt(const std::vector<Motion>& motions, double initial, int64_t frame,
                    double value) noexcept {
    if (motions.empty()) return initial == value;
    const Motion& last = motions.back();
    return last.start <= frame && last.end <= frame && last.to == value;
}

// Forgets the motions wholly before `dispatched`, except the last one that started.
inline void forget(std::vector<Motion>& motions, int64_t dispatched) {
    size_t drop = 0;
    while (drop + 1 < motions.size() && motions[drop + 1].start <= dispatched)
        ++drop;
    motions.erase(motions.begin(), motions.begin() + std::ptrdiff_t(drop));
}

} // namespace segue::motion
