// Speaker panning: constant power for every layout, one speaker at its own azimuth, the tangent law
// (an independent form of 2D VBAP) between every pair, spread, and the layouts' WAV masks.
#include "segue/core/spatial/SpeakerLayout.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace segue::spatial;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
const Layout kAll[] = {Layout::Mono, Layout::Stereo, Layout::Quad, Layout::Surround51, Layout::Surround71};
} // namespace

TEST_CASE("Speaker panning keeps the power at 1 for every layout, azimuth and spread", "[spatial]") {
    for (const Layout l : kAll) {
        const SpeakerLayout& layout = speakerLayout(l);
        for (const double spread : {0.0, 0.3, 1.0})
            for (int i = 0; i < 720; ++i) {
                double g[kMaxSpeakers];
                panGainsDouble(layout, (i * 0.5 - 180.0) * kDeg, spread, g);
                double power = 0.0;
                for (int c = 0; c < layout.channels; ++c) {
                    CHECK(g[c] >= 0.0);
                    power += g[c] * g[c];
                }
                INFO(toString(l) << " azimuth " << i * 0.5 - 180.0 << " spread " << spread);
                CHECK(std::fabs(power - 1.0) < 1e-6);
                if (layout.lfeChannel >= 0) CHECK(g[layout.lfeChannel] == 0.0);
            }
    }
}

TEST_CASE("A source at a speaker's azimuth plays from that speaker alone", "[spatial]") {
    for (const Layout l : kAll) {
        const SpeakerLayout& layout = speakerLayout(l);
        for (int s = 0; s < layout.channels; ++s) {
            if (s == layout.lfeChannel) continue;
            double g[kMaxSpeakers];
            panGainsDouble(layout, layout.azimuthsDeg[size_t(s)] * kDeg, 0.0, g);
            for (int c = 0; c < layout.channels; ++c) {
                INFO(toString(l) << " speaker " << layout.names[size_t(s)] << " channel " << c);
                CHECK(std::fabs(g[c] - (c == s ? 1.0 : 0.0)) < 1e-12);
            }
        }
    }
}

TEST_CASE("Pairwise panning follows the tangent law between every pair of speakers", "[spatial]") {
    // For speakers at phi_c +- phi_0 and a source at phi: tan(phi - phi_c) / tan(phi_0) = (g1 - g2) / (g1 +
    // g2).
    for (const Layout l : {Layout::Stereo, Layout::Quad, Layout::Surround51, Layout::Surround71}) {
        const SpeakerLayout& layout = speakerLayout(l);
        int order[kMaxSpeakers], n = 0;
        for (int c = 0; c < layout.channels; ++c)
            if (c != layout.lfeChannel) order[n++] = c;
        for (int a = 1; a < n; ++a) // insertion sort by azimuth (at most 7 speakers)
            for (int b = a;
                 b > 0 && layout.azimuthsDeg[size_t(order[b])] < layout.azimuthsDeg[size_t(order[b - 1])];
                 --b)
                std::swap(order[b], order[b - 1]);
        for (int i = 0; i < n; ++i) {
            const int lo = order[i], hi = order[(i + 1) % n];
            double arc = layout.azimuthsDeg[hi] - layout.azimuthsDeg[lo];
            if (arc <= 0.0) arc += 360.0;
            if (arc > 180.0) continue; // stereo's back pair does not exist
            const double centre = layout.azimuthsDeg[lo] + arc / 2.0, half = arc / 2.0;
            for (int k = 1; k < 10; ++k) {
                const double phi = layout.azimuthsDeg[lo] + arc * k / 10.0;
                double g[kMaxSpeakers];
                panGainsDouble(layout, phi * kDeg, 0.0, g);
                const double expected = std::tan((phi - centre) * kDeg) / std::tan(half * kDeg);
                INFO(toString(l) << " pair " << layout.names[lo] << "-" << layout.names[hi] << " at " << phi);
                CHECK(std::fabs((g[hi] - g[lo]) / (g[hi] + g[lo]) - expected) < 1e-9);
                for (int c = 0; c < layout.channels; ++c)
                    if (c != lo && c != hi) CHECK(g[c] == 0.0);
            }
        }
    }
}

TEST_CASE("Stereo mirrors sources behind to the front and holds them inside the pair", "[spatial]") {
    const SpeakerLayout& stereo = speakerLayout(Layout::Stereo);
    double front[2], back[2], far[2];
    panGainsDouble(stereo, 20.0 * kDeg, 0.0, front);
    panGainsDouble(stereo, 160.0 * kDeg, 0.0, back);
    CHECK(std::fabs(front[0] - back[0]) < 1e-12);
    CHECK(std::fabs(front[1] - back[1]) < 1e-12);
    panGainsDouble(stereo, 80.0 * kDeg, 0.0, far);
    CHECK(far[0] == 1.0);
    CHECK(far[1] == 0.0);
    // Centre: -3 dB in each, as the 2D pan law of today's stereo voices.
    double centre[2];
    panGainsDouble(stereo, 0.0, 0.0, centre);
    CHECK(std::fabs(centre[0] - std::sqrt(0.5)) < 1e-12);
    CHECK(std::fabs(centre[1] - std::sqrt(0.5)) < 1e-12);
}

TEST_CASE("Spread 1 plays every speaker at the same level, and float gains match the double ones", "[spatial]") {
    const SpeakerLayout& layout = speakerLayout(Layout::Surround71);
    double g[kMaxSpeakers];
    panGainsDouble(layout, 37.0 * kDeg, 1.0, g);
    for (int c = 0; c < layout.channels; ++c)
        CHECK(std::fabs(g[c] - (c == layout.lfeChannel ? 0.0 : std::sqrt(1.0 / 7.0))) < 1e-12);
    float f[kMaxSpeakers];
    panGains(layout, 37.0 * kDeg, 0.4, f);
    panGainsDouble(layout, 37.0 * kDeg, 0.4, g);
    for (int c = 0; c < layout.channels; ++c)
        CHECK(std::fabs(double(f[c]) - g[c]) < 1e-7);
}

TEST_CASE("Layouts: channel counts, SMPTE order and WAV channel masks", "[spatial]") {
    CHECK(speakerLayout(Layout::Mono).channels == 1);
    CHECK(speakerLayout(Layout::Stereo).wavChannelMask == 0x3);
    CHECK(speakerLayout(Layout::Quad).wavChannelMask == 0x33);
    CHECK(speakerLayout(Layout::Surround51).channels == 6);
    CHECK(speakerLayout(Layout::Surround51).wavChannelMask == 0x60F);
    CHECK(std::string(speakerLayout(Layout::Surround51).names[3]) == "LFE");
    CHECK(speakerLayout(Layout::Surround71).channels == 8);
    CHECK(speakerLayout(Layout::Surround71).wavChannelMask == 0x63F);
    CHECK(std::string(speakerLayout(Layout::Surround71).names[6]) == "Ls");
    Layout parsed{};
    REQUIRE(parseLayout("7.1", parsed));
    CHECK(parsed == Layout::Surround71);
    CHECK(!parseLayout("7.1.4", parsed));
}
