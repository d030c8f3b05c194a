// BinauralRenderer: impulse responses against the SOFA file as libmysofa reads it (ITD within one frame,
// the measured HRIR within the filter's window), ears and levels, energy, near field, a direction sweep
// without clicks, and renders that do not depend on the block size or the instruction set. The reference
// (spatial/SofaReference.h) reads the file with libmysofa directly, not through Hrtf.
#include "spatial/SofaReference.h"

#include "dsp/SimdPath.h"
#include "segue/core/spatial/BinauralRenderer.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace segue;
using namespace segue::spatial;
const std::string kKemarSofa = "/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa";

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kRate = 48000;

std::shared_ptr<const Hrtf> kemar() {
    static const std::shared_ptr<const Hrtf> hrtf = [] {
        auto loaded = Hrtf::load(kKemarSofa, {.sampleRate = kRate}); // the default 128 taps
        REQUIRE(loaded);
        return *loaded;
    }();
    return hrtf;
}

struct Stereo {
    std::vector<float> left, right;
};

// The renderer's response to a unit impulse, static at `direction` and `distance`.
Stereo impulseResponse(const Vec3& direction, double distance = 1.4, int frames = 256) {
    BinauralRenderer r;
    REQUIRE(r.prepare(kemar()));
    r.setTarget(direction, distance, 64);
    std::vector<float> in(static_cast<size_t>(frames), 0.0f);
    in[0] = 1.0f;
    Stereo out{std::vector<float>(in.size(), 0.0f), std::vector<float>(in.size(), 0.0f)};
    r.render(in.data(), out.left.data(), out.right.data(), frames);
    return out;
}

std::vector<double> toDouble(const std::vector<float>& x) {
    return std::vector<double>(x.begin(), x.end());
}

double energyOf(const std::vector<float>& x) {
    double e = 0.0;
    for (const float v : x)
        e += double(v) * double(v);
    return e;
}

int firstAbove(const std::vector<float>& x, double fraction) {
    float peak = 0.0f;
    for (const float v : x)
        peak = std::max(peak, std::fabs(v));
    for (size_t i = 0; i < x.size(); ++i)
        if (std::fabs(x[i]) >= fraction * peak) return int(i);
    return -1;
}

// A sweep: a 1 kHz sine while the source circles the head once in 0.5 s at 20 degrees up, a new target
// every `gridFrames`, crossfaded over `fadeFrames`, rendered in blocks of `block` frames.
Stereo sweep(int gridFrames, int64_t fadeFrames, int block, int frames = kRate / 2) {
    BinauralRenderer r;
    REQUIRE(r.prepare(kemar()));
    Stereo out{std::vector<float>(size_t(frames), 0.0f), std::vector<float>(size_t(frames), 0.0f)};
    std::vector<float> in(static_cast<size_t>(frames));
    for (int n = 0; n < frames; ++n)
        in[size_t(n)] = float(0.5 * std::sin(2.0 * std::numbers::pi * 1000.0 * n / kRate));
    int done = 0;
    while (done < frames) {
        int n = std::min(block, frames - done);
        if (done % gridFrames == 0) {
            const double azimuth = 360.0 * double(done) / double(frames);
            r.setTarget(Hrtf::directionFromAngles(azimuth * kDeg, 20.0 * kDeg), 1.4, fadeFrames);
        }
        n = std::min(n, gridFrames - done % gridFrames);
        r.render(in.data() + done, out.left.data() + done, out.right.data() + done, n);
        done += n;
    }
    return out;
}

double maxSecondDifference(const std::vector<float>& y, int from) {
    double worst = 0.0;
    for (size_t n = size_t(from) + 2; n < y.size(); ++n)
        worst = std::max(worst, std::fabs(double(y[n]) - 2.0 * double(y[n - 1]) + double(y[n - 2])));
    return worst;
}

} // namespace

TEST_CASE("Binaural ITD is within one frame of the SOFA data's at measured directions",
          "[spatial][binaural]") {
    // Both ITDs by the same estimator: the interaural cross-correlation's peak (+-1 ms), the data's at
    // 44.1 kHz scaled to 48 kHz frames, the renderer's on its impulse response.
    const reference::RawSofa raw = reference::readRawSofa(kKemarSofa);
    const double scale = kRate / raw.sampleRate;
    int compared = 0;
    double worst = 0.0;
    for (const reference::RawMeasurement& m : raw.measurements) {
        const bool onGrid = std::fmod(m.azimuthDeg, 30.0) == 0.0 || std::fmod(m.azimuthDeg, 45.0) == 0.0;
        if (!onGrid || std::fabs(m.elevationDeg) > 40.0) continue;
        const double dataItd = reference::crossCorrelationItd(m.ear[0], m.ear[1], 45) * scale;
        const Stereo ir =
            impulseResponse(Hrtf::directionFromAngles(m.azimuthDeg * kDeg, m.elevationDeg * kDeg));
        const double renderedItd = reference::crossCorrelationItd(toDouble(ir.left), toDouble(ir.right), 48);
        INFO("azimuth " << m.azimuthDeg << " elevation " << m.elevationDeg << ": data " << dataItd
                        << " frames, rendered " << renderedItd);
        CHECK(std::fabs(renderedItd - dataItd) <= 1.0);
        worst = std::max(worst, std::fabs(renderedItd - dataItd));
        ++compared;
    }
    INFO("worst ITD difference " << worst << " frames over " << compared << " directions");
    CHECK(compared >= 60);
    CHECK(worst <= 1.0);
}

TEST_CASE("A source on the left is earlier and louder in the left ear, and on the right in the right",
          "[spatial][binaural]") {
    for (const double side : {-1.0, 1.0}) { // Segue: -X is left
        const Stereo ir = impulseResponse({side, 0.0, 0.0});
        const std::vector<float>& near = side < 0.0 ? ir.left : ir.right;
        const std::vector<float>& far = side < 0.0 ? ir.right : ir.left;
        const double ildDb = 10.0 * std::log10(energyOf(near) / energyOf(far));
        const int lead = firstAbove(far, 0.1) - firstAbove(near, 0.1);
        INFO((side < 0.0 ? "left" : "right")
             << ": near ear louder by " << ildDb << " dB and earlier by " << lead << " frames");
        CHECK(ildDb > 8.0); // KEMAR at 90 degrees: 11.9 dB
        CHECK(lead >= 20);  // about 0.6 ms
    }
    // Ahead: the same in both ears (KEMAR's normal-pinna set is symmetric) within 0.01 dB.
    const Stereo ahead = impulseResponse({0.0, 0.0, -1.0});
    CHECK(std::fabs(10.0 * std::log10(energyOf(ahead.left) / energyOf(ahead.right))) < 0.01);
}

TEST_CASE("At a measured direction the renderer's response is the measured HRIR within its window",
          "[spatial][binaural]") {
    // The response of each ear over its filter window [whole delay, whole delay + taps) against the raw HRIR
    // resampled by the tests' own sinc, at the same times (the renderer's common delay removed, its delay
    // quantised to 1/16 frame as it plays it: unquantised, the error is -30 dB, a 1/32-frame shift at
    // 16 kHz).
    const reference::RawSofa raw = reference::readRawSofa(kKemarSofa);
    const std::shared_ptr<const Hrtf> h = kemar();
    double worstDb = -300.0, worstOutside = 0.0;
    for (int m = 0; m < h->measuredCount(); m += 11) {
        const reference::RawMeasurement& r = raw.measurements[size_t(h->sofaIndex(m))];
        const Stereo ir = impulseResponse(h->direction(m));
        for (int ear = 0; ear < 2; ++ear) {
            const std::vector<float>& y = ear == 0 ? ir.left : ir.right;
            const int whole = int(std::floor(h->delayFrames(m, Ear(ear)) + 1.0 / 32.0));
            double error = 0.0, signal = 0.0, outside = 0.0;
            for (int n = 0; n < int(y.size()); ++n) {
                if (n < whole || n >= whole + h->filterFrames()) {
                    outside = std::max(outside, double(std::fabs(y[size_t(n)])));
                    continue;
                }
                // The renderer plays the delay to 1/16 frame (Hrtf::kDelayPhases): the data at that time.
                const double delay = h->delayFrames(m, Ear(ear));
                const double played = std::round(delay * Hrtf::kDelayPhases) / Hrtf::kDelayPhases;
                const double t = (n + h->removedDelayFrames() + delay - played) * raw.sampleRate / kRate;
                const double expected = reference::sincAt(r.ear[ear], t, 0.5);
                error += (y[size_t(n)] - expected) * (y[size_t(n)] - expected);
                signal += expected * expected;
            }
            worstDb = std::max(worstDb, 10.0 * std::log10(error / signal));
            worstOutside = std::max(worstOutside, outside);
        }
    }
    INFO("worst error in the window " << worstDb << " dB; largest sample outside it " << worstOutside);
    CHECK(worstDb < -40.0);     // measured -47 dB: Segue's 32-tap resampler against the tests' 128-tap sinc
    CHECK(worstOutside == 0.0); // a truncated FIR: nothing before its delay or after its taps
}

TEST_CASE("Binaural rendering keeps the interpolated energy, and the near field raises the ILD",
          "[spatial][binaural]") {
    const std::shared_ptr<const Hrtf> h = kemar();
    std::mt19937 random(11);
    std::uniform_real_distribution<double> az(-180.0, 180.0), z(-1.0, 1.0);
    double worst = 0.0;
    for (int i = 0; i < 100; ++i) {
        const Vec3 d = Hrtf::directionFromAngles(az(random) * kDeg, std::asin(z(random)));
        const HrtfWeights w = h->weights(d);
        const Stereo ir = impulseResponse(d);
        for (int ear = 0; ear < 2; ++ear) {
            // The energies at the phase the renderer uses (the delay's fraction to 1/16 frame).
            double delay = 0.0, expected = 0.0;
            for (int k = 0; k < 3; ++k)
                delay += w.weight[size_t(k)] * h->delayFrames(w.measurement[size_t(k)], Ear(ear));
            const int phase = int(std::lround((delay - std::floor(delay)) * Hrtf::kDelayPhases)) % 16;
            for (int k = 0; k < 3; ++k)
                expected += w.weight[size_t(k)] * h->alignedEnergy(w.measurement[size_t(k)], Ear(ear), phase);
            worst = std::max(worst, std::fabs(energyOf(ear == 0 ? ir.left : ir.right) / expected - 1.0));
        }
    }
    INFO("worst relative energy error " << worst);
    CHECK(worst < 1e-5);

    // Near field: 0.25 m to the left, the left ear gains (r / r_L) / (R / r_L(R)) (ears at +-8.75 cm).
    const Vec3 left{-1.0, 0.0, 0.0};
    const Stereo far = impulseResponse(left, 1.4), near = impulseResponse(left, 0.25);
    const double gainLeftDb = 10.0 * std::log10(energyOf(near.left) / energyOf(far.left));
    const double gainRightDb = 10.0 * std::log10(energyOf(near.right) / energyOf(far.right));
    const double expectedLeft = 20.0 * std::log10((0.25 / 0.1625) / (1.4 / 1.3125));
    const double expectedRightAxis = 20.0 * std::log10((0.25 / 0.3375) / (1.4 / 1.4875));
    INFO("near field: left " << gainLeftDb << " dB (expected " << expectedLeft << "), right " << gainRightDb
                             << " dB (expected " << expectedRightAxis << ")");
    CHECK(std::fabs(gainLeftDb - expectedLeft) < 0.01);       // +3.2 dB
    CHECK(std::fabs(gainRightDb - expectedRightAxis) < 0.01); // -2.1 dB: the ILD grows by 5.3 dB
    // At and beyond the measured distance nothing changes; below the minimum the 0.15 m gains hold.
    const Stereo beyond = impulseResponse(left, 5.0), closest = impulseResponse(left, 0.01),
                 minimum = impulseResponse(left, 0.15);
    CHECK(energyOf(beyond.left) == energyOf(far.left));
    CHECK(energyOf(closest.left) == energyOf(minimum.left));
}

TEST_CASE("A direction sweep crossfaded over the grid has no discontinuity", "[spatial][binaural]") {
    // The largest second difference of the output of a 1 kHz sine, against the static renders at the same
    // elevation: a click or an ITD jump raises it; a crossfade over each 256-frame segment must not.
    double staticWorst = 0.0;
    for (int a = 0; a < 360; a += 5) {
        BinauralRenderer r;
        REQUIRE(r.prepare(kemar()));
        r.setTarget(Hrtf::directionFromAngles(a * kDeg, 20.0 * kDeg), 1.4, 1);
        std::vector<float> in(2048), l(2048, 0.0f), rr(2048, 0.0f);
        for (int n = 0; n < 2048; ++n)
            in[size_t(n)] = float(0.5 * std::sin(2.0 * std::numbers::pi * 1000.0 * n / kRate));
        r.render(in.data(), l.data(), rr.data(), 2048);
        staticWorst = std::max({staticWorst, maxSecondDifference(l, 200), maxSecondDifference(rr, 200)});
    }
    const Stereo faded = sweep(256, 256, 512);
    const Stereo switched = sweep(256, 1, 512); // the same targets switched in one frame
    const double fadedWorst =
        std::max(maxSecondDifference(faded.left, 200), maxSecondDifference(faded.right, 200));
    const double switchedWorst =
        std::max(maxSecondDifference(switched.left, 200), maxSecondDifference(switched.right, 200));
    INFO("largest second difference: static " << staticWorst << ", crossfaded sweep " << fadedWorst
                                              << ", switched sweep " << switchedWorst);
    CHECK(fadedWorst <= 1.1 * staticWorst);
    CHECK(switchedWorst > 1.5 * staticWorst); // the measure sees a switch: the test can fail
}

TEST_CASE("Binaural renders are bit-identical at any block size and on every instruction set",
          "[spatial][binaural]") {
    const Stereo reference = sweep(128, 128, 4096);
    for (const int block : {1, 64, 479}) {
        const Stereo s = sweep(128, 128, block);
        INFO("block " << block);
        CHECK(s.left == reference.left);
        CHECK(s.right == reference.right);
    }
    for (const dsp::SimdPath path : {dsp::SimdPath::Scalar, dsp::SimdPath::Sse2}) {
        dsp::setSimdPathLimit(path);
        const Stereo s = sweep(128, 128, 4096);
        dsp::setSimdPathLimit(dsp::SimdPath::Avx);
        INFO("path " << dsp::toString(path));
        CHECK(s.left == reference.left);
        CHECK(s.right == reference.right);
    }
    // A target given during a crossfade waits for it: 100-frame segments faded over 300 frames.
    BinauralRenderer r;
    REQUIRE(r.prepare(kemar()));
    std::vector<float> in(100, 0.25f), l(100, 0.0f), rr(100, 0.0f);
    r.setTarget({-1.0, 0.0, 0.0}, 1.4, 300);
    r.setTarget({1.0, 0.0, 0.0}, 1.4, 300); // starts the fade to the right
    r.render(in.data(), l.data(), rr.data(), 100);
    CHECK(r.fading());
    r.setTarget({0.0, 0.0, -1.0}, 1.4, 300); // pending
    CHECK(r.itdFrames() < -25.0);            // still fading to the right
    for (int i = 0; i < 2; ++i)
        r.render(in.data(), l.data(), rr.data(), 100);
    CHECK(r.fading()); // the pending target (ahead) started at frame 300
    CHECK(std::fabs(r.itdFrames()) < 1e-9);
}

TEST_CASE("BinauralRenderer refuses a missing Hrtf and bad settings", "[spatial][binaural]") {
    BinauralRenderer r;
    auto none = r.prepare(nullptr);
    REQUIRE_FALSE(none);
    CHECK(none.error().code == ErrorCode::InvalidArgument);
    auto bad = r.prepare(kemar(), {.headRadiusMetres = 0.1, .nearFieldMinMetres = 0.05});
    REQUIRE_FALSE(bad);
    CHECK(bad.error().message.find("nearFieldMinMetres") != std::string::npos);
    CHECK_FALSE(r.prepared());
    // Unprepared, render adds nothing.
    std::vector<float> in(16, 1.0f), l(16, 0.0f), rr(16, 0.0f);
    r.render(in.data(), l.data(), rr.data(), 16);
    CHECK(energyOf(l) + energyOf(rr) == 0.0);
}
