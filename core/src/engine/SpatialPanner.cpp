// SpatialPanner (SpatialPanner.h): pairwise 2D VBAP from a direction vector, the speaker pairs and their
// inverse bases prepared once per layout.
#include "SpatialPanner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segue::detail {

SpatialPanner::SpatialPanner(const spatial::SpeakerLayout& layout) noexcept : m_layout(&layout) {
    int order[spatial::kMaxSpeakers];
    int n = 0;
    for (int c = 0; c < layout.channels; ++c)
        if (c != layout.lfeChannel) order[n++] = c;
    m_speakers = n;
    if (n < 2) return;
    std::sort(order, order + n,
              [&](int a, int b) { return layout.azimuthsDeg[size_t(a)] < layout.azimuthsDeg[size_t(b)]; });
    constexpr double kDegree = std::numbers::pi / 180.0;
    for (int i = 0; i < n; ++i) {
        const int lo = order[i], hi = order[(i + 1) % n];
        double arc = layout.azimuthsDeg[size_t(hi)] - layout.azimuthsDeg[size_t(lo)];
        if (arc <= 0.0) arc += 360.0;
        if (arc >= 180.0) continue; // stereo's pair through the back: a source there is mirrored to the front
        const double a = layout.azimuthsDeg[size_t(lo)] * kDegree, b = a + arc * kDegree;
        const double ax = std::cos(a), ay = std::sin(a), bx = std::cos(b), by = std::sin(b);
        const double det = ax * by - ay * bx;
        Pair& pair = m_pairs[m_pairCount++];
        pair.lo = lo;
        pair.hi = hi;
        pair.inverse[0][0] = by / det;
        pair.inverse[0][1] = -bx / det;
        pair.inverse[1][0] = -ay / det;
        pair.inverse[1][1] = ax / det;
    }
}

void SpatialPanner::gains(double forward, double left, double spread, double* gains) const noexcept {
    const spatial::SpeakerLayout& layout = *m_layout;
    std::fill(gains, gains + layout.channels, 0.0);
    if (m_pairCount == 0) { // mono
        gains[0] = 1.0;
        return;
    }
    if (forward == 0.0 && left == 0.0) forward = 1.0; // no direction: straight ahead
    // Stereo cannot place a source behind: mirrored to the front (and, below, held at a speaker beyond it).
    if (layout.layout == spatial::Layout::Stereo) forward = std::fabs(forward);
    // The pair whose arc holds the direction: both of its gains are >= 0. Stereo has one pair: a source
    // outside it gets a negative gain on one speaker, clamped to 0, which leaves it at the other.
    int best = 0;
    double bestLo = 0.0, bestHi = 0.0, bestWorst = -1e300;
    for (int i = 0; i < m_pairCount; ++i) {
        const Pair& p = m_pairs[i];
        const double gLo = p.inverse[0][0] * forward + p.inverse[0][1] * left;
        const double gHi = p.inverse[1][0] * forward + p.inverse[1][1] * left;
        const double worst = std::min(gLo, gHi);
        if (worst > bestWorst) {
            best = i;
            bestLo = gLo;
            bestHi = gHi;
            bestWorst = worst;
        }
        if (worst >= 0.0) break;
    }
    bestLo = std::max(0.0, bestLo);
    bestHi = std::max(0.0, bestHi);
    const double norm = std::sqrt(bestLo * bestLo + bestHi * bestHi);
    gains[m_pairs[best].lo] = bestLo / norm;
    gains[m_pairs[best].hi] = bestHi / norm;
    const double s = std::clamp(spread, 0.0, 1.0);
    if (s == 0.0) return;
    for (int c = 0; c < layout.channels; ++c)
        if (c != layout.lfeChannel) gains[c] = std::sqrt((1.0 - s) * gains[c] * gains[c] + s / m_speakers);
}

} // namespace segue::detail
