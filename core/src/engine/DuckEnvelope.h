#pragma once
// The ducking envelope of one rule (docs/parameters.md#ducking-and-sidechain), one call per frame on the
// audio thread. The state is integer, so the envelope at frame n is a closed form of the trigger history,
// the same on every run and at every block size:
//   engaged(n) = trigger(n), or trigger(m) for some m in [n - holdFrames, n)
//   amount(n)  = min(1, amount(n-1) + 1/A) when engaged, else max(0, amount(n-1) - 1/R)
//                (A = max(attackFrames, 1), R = max(releaseFrames, 1); amount(-1) = 0)
//   gainDb(n)  = depthDb * amount(n)
// amount is kept as an integer count of 1/(A R) steps: attack adds R, release takes A. noexcept, no
// allocation: [audio] (and [any] for tests).

#include <algorithm>
#include <cstdint>

namespace segue::detail {

struct DuckEnvelope {
    // Immutable after setup.
    int64_t attackSteps = 1;  // R: added per engaged frame
    int64_t releaseSteps = 1; // A: taken per released frame
    int64_t fullSteps = 1;    // A * R: amount 1
    int64_t holdFrames = 0;
    double depthDb = 0.0;
    // State.
    int64_t position = 0; // amount * fullSteps
    int64_t holdLeft = 0; // engaged frames left after the trigger ended

    void setup(double depth, int64_t attackFrames, int64_t holdFramesIn, int64_t releaseFrames) noexcept {
        const int64_t a = std::max<int64_t>(attackFrames, 1), r = std::max<int64_t>(releaseFrames, 1);
        attackSteps = r;
        releaseSteps = a;
        fullSteps = a * r;
        holdFrames = std::max<int64_t>(holdFramesIn, 0);
        depthDb = depth;
    }
    void reset() noexcept { position = holdLeft = 0; }
    bool atRest() const noexcept { return position == 0 && holdLeft == 0; }
    // Advances one frame; returns the frame's gain in dB (<= 0).
    double step(bool trigger) noexcept {
        bool engaged = trigger;
        if (trigger)
            holdLeft = holdFrames;
        else if (holdLeft > 0) {
            --holdLeft;
            engaged = true;
        }
        position = engaged ? std::min(fullSteps, position + attackSteps)
                           : std::max<int64_t>(0, position - releaseSteps);
        return gainDb();
    }
    double amount() const noexcept { return double(position) / double(fullSteps); }
    double gainDb() const noexcept { return position == 0 ? 0.0 : depthDb * amount(); }
};

} // namespace segue::detail
