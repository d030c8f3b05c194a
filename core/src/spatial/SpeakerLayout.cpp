#include "segue/core/spatial/SpeakerLayout.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segue::spatial {

namespace {

constexpr SpeakerLayout kLayouts[] = {
    {Layout::Mono, 1, 0x4, -1, {0.0}, {"C"}},
    {Layout::Stereo, 2, 0x3, -1, {30.0, -30.0}, {"L", "R"}},
    {Layout::Quad, 4, 0x33, -1, {45.0, -45.0, 135.0, -135.0}, {"FL", "FR", "BL", "BR"}},
    {Layout::Surround51,
     6,
     0x60F,
     3,
     {30.0, -30.0, 0.0, 0.0, 110.0, -110.0},
     {"L", "R", "C", "LFE", "Ls", "Rs"}},
    {Layout::Surround71,
     8,
     0x63F,
     3,
     {30.0, -30.0, 0.0, 0.0, 150.0, -150.0, 90.0, -90.0},
     {"L", "R", "C", "LFE", "Lb", "Rb", "Ls", "Rs"}},
};

constexpr const char* kLayoutNames[] = {"mono", "stereo", "quad", "5.1", "7.1"};

constexpr double kDegree = std::numbers::pi / 180.0;

// The angle in (-pi, pi].
double wrapped(double angle) noexcept {
    angle = std::remainder(angle, 2.0 * std::numbers::pi);
    return angle <= -std::numbers::pi ? angle + 2.0 * std::numbers::pi : angle;
}

// The point-source gains (VBAP between the two speakers around `azimuth`), power-normalised.
void pointGains(const SpeakerLayout& layout, double azimuth, double* gains) noexcept {
    std::fill(gains, gains + layout.channels, 0.0);
    if (layout.channels == 1) {
        gains[0] = 1.0;
        return;
    }
    if (layout.layout == Layout::Stereo) {
        // Mirrored to the front, then held inside the pair: beyond a speaker the source sounds from it alone.
        if (std::fabs(azimuth) > std::numbers::pi / 2.0)
            azimuth = wrapped((azimuth > 0.0 ? std::numbers::pi : -std::numbers::pi) - azimuth);
        const double edge = layout.azimuthsDeg[0] * kDegree;
        azimuth = std::clamp(azimuth, -edge, edge);
    }
    // The speakers (not the LFE) sorted by azimuth.
    int order[kMaxSpeakers];
    int n = 0;
    for (int c = 0; c < layout.channels; ++c)
        if (c != layout.lfeChannel) order[n++] = c;
    for (int a = 1; a < n; ++a) // insertion sort by azimuth (at most 7 speakers)
        for (int b = a;
             b > 0 && layout.azimuthsDeg[size_t(order[b])] < layout.azimuthsDeg[size_t(order[b - 1])]; --b)
            std::swap(order[b], order[b - 1]);
    // The pair (lo, hi) whose arc, counter-clockwise from lo to hi, holds the source.
    for (int i = 0; i < n; ++i) {
        const int lo = order[i], hi = order[(i + 1) % n];
        const double a = layout.azimuthsDeg[size_t(lo)] * kDegree;
        double arc = layout.azimuthsDeg[size_t(hi)] * kDegree - a;
        if (arc <= 0.0) arc += 2.0 * std::numbers::pi;
        double offset = azimuth - a;
        while (offset < 0.0)
            offset += 2.0 * std::numbers::pi;
        if (offset > arc) continue;
        if (arc > std::numbers::pi) continue; // stereo's pair through the back (the source is in front)
        // Solve p = g_lo * l_lo + g_hi * l_hi for unit vectors in the plane (Pulkki's 2D VBAP).
        const double px = std::cos(azimuth), py = std::sin(azimuth);
        const double ax = std::cos(a), ay = std::sin(a);
        const double bx = std::cos(a + arc), by = std::sin(a + arc);
        const double det = ax * by - ay * bx;
        double gLo = (px * by - py * bx) / det;
        double gHi = (ax * py - ay * px) / det;
        gLo = std::max(0.0, gLo);
        gHi = std::max(0.0, gHi);
        const double norm = std::sqrt(gLo * gLo + gHi * gHi);
        gains[lo] = gLo / norm;
        gains[hi] = gHi / norm;
        return;
    }
}

} // namespace

const SpeakerLayout& speakerLayout(Layout layout) noexcept {
    return kLayouts[size_t(layout)];
}

const char* toString(Layout layout) noexcept {
    return kLayoutNames[size_t(layout)];
}

bool parseLayout(const std::string& name, Layout& out) noexcept {
    for (size_t i = 0; i < std::size(kLayoutNames); ++i)
        if (name == kLayoutNames[i]) {
            out = Layout(i);
            return true;
        }
    return false;
}

void panGainsDouble(const SpeakerLayout& layout, double azimuthRad, double spread, double* gains) noexcept {
    pointGains(layout, wrapped(std::isfinite(azimuthRad) ? azimuthRad : 0.0), gains);
    const double s = std::clamp(std::isnan(spread) ? 0.0 : spread, 0.0, 1.0);
    if (s == 0.0) return;
    const int speakers = layout.channels - (layout.lfeChannel >= 0 ? 1 : 0);
    for (int c = 0; c < layout.channels; ++c)
        if (c != layout.lfeChannel) gains[c] = std::sqrt((1.0 - s) * gains[c] * gains[c] + s / speakers);
}

void panGains(const SpeakerLayout& layout, double azimuthRad, double spread, float* gains) noexcept {
    double g[kMaxSpeakers];
    panGainsDouble(layout, azimuthRad, spread, g);
    for (int c = 0; c < layout.channels; ++c)
        gains[c] = float(g[c]);
}

} // namespace segue::spatial
