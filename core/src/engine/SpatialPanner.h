#pragma once
// SpatialPanner: the pan gains of spatial::panGains (pairwise 2D VBAP, constant power, spread) for the
// engine's grid evaluations, computed from a direction vector instead of an azimuth: the speaker pairs
// and their inverse bases are prepared once per layout (at engine creation), so an evaluation takes no
// trigonometry and no sort. It is the same model as spatial::panGainsDouble (the reference), which the
// tests hold it to (1e-12), including stereo's mirroring of a source behind and holding one beyond a
// speaker at that speaker. [any] once built; immutable.

#include "segue/core/spatial/SpeakerLayout.h"

namespace segue::detail {

class SpatialPanner {
public:
    explicit SpatialPanner(const spatial::SpeakerLayout& layout) noexcept;
    // The gains of a source in direction (forward, left) from the listener (any length; zero = straight
    // ahead), spread 0..1, into gains[0, channels).
    void gains(double forward, double left, double spread, double* gains) const noexcept;
    const spatial::SpeakerLayout& layout() const noexcept { return *m_layout; }

private:
    struct Pair {
        int lo = 0, hi = 0;        // channels, hi counter-clockwise from lo
        double inverse[2][2] = {}; // p = g_lo l_lo + g_hi l_hi  =>  (g_lo, g_hi) = inverse p
    };
    const spatial::SpeakerLayout* m_layout;
    Pair m_pairs[spatial::kMaxSpeakers];
    int m_pairCount = 0;
    int m_speakers = 0; // channels without the LFE
};

} // namespace segue::detail
