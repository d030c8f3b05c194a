// Hrtf: the MIT KEMAR set loaded and prepared at 48 kHz, checked against the file as libmysofa reads it
// (spatial/SofaReference.h): the coordinate mapping, which ear is which, the interpolation at and between
// measured directions, energy preservation, resampling to other rates, and the errors of bad files.
#include "TestSupport.h"
#include "spatial/SofaReference.h"

#include "segue/core/spatial/Hrtf.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

using namespace segue;
using namespace segue::spatial;
const std::string kKemarSofa = "/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa";

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const Hrtf& kemar() {
    static const std::shared_ptr<const Hrtf> hrtf = [] {
        auto loaded = Hrtf::load(kKemarSofa, {.sampleRate = 48000}); // the default 128 taps
        REQUIRE(loaded);
        return *loaded;
    }();
    return *hrtf;
}

double energyOf(const float* taps, int n) {
    double e = 0.0;
    for (int i = 0; i < n; ++i)
        e += double(taps[i]) * double(taps[i]);
    return e;
}

} // namespace

TEST_CASE("Hrtf prepares MIT KEMAR: 710 directions at 1.4 m, one virtual one below, a closed triangulation",
          "[spatial][hrtf]") {
    const Hrtf& h = kemar();
    CHECK(h.measuredCount() == 710);
    CHECK(h.measurementCount() == 711); // the gap below -40 degrees, closed at its centre
    CHECK(h.dataSampleRate() == 44100.0);
    CHECK(h.sampleRate() == 48000);
    CHECK(std::fabs(h.distanceMetres() - 1.4) < 1e-6);
    CHECK(h.leadFrames() == 5); // 0.1 ms at 48 kHz, rounded up
    // A closed triangulated sphere: Euler's formula, T = 2 V - 4.
    CHECK(int(h.triangles().size()) == 2 * h.measurementCount() - 4);
    const Vec3 below = h.direction(710);
    CHECK(h.sofaIndex(710) == -1);
    CHECK(std::fabs(below.y + 1.0) < 1e-9);
    // The common delay removed is the earliest start: 28 samples at 44.1 kHz less the lead, about 25 frames.
    CHECK(h.removedDelayFrames() > 20.0);
    CHECK(h.removedDelayFrames() < 35.0);
    // The largest ITD of KEMAR is about 0.65 ms: 31 frames at 48 kHz; every delay is in 0 .. 40 frames.
    CHECK(h.maxDelayFrames() > 28.0);
    CHECK(h.maxDelayFrames() < 40.0);
}

TEST_CASE("SOFA azimuth and elevation map to Segue's coordinates: left is -X, up is +Y, ahead is -Z",
          "[spatial][hrtf]") {
    const Hrtf& h = kemar();
    const reference::RawSofa raw = reference::readRawSofa(kKemarSofa);
    REQUIRE(raw.measurements.size() == 710);
    // Each prepared measurement's direction is its SOFA (azimuth, elevation) through directionFromAngles.
    double worst = 0.0;
    for (int m = 0; m < h.measuredCount(); ++m) {
        const reference::RawMeasurement& r = raw.measurements[size_t(h.sofaIndex(m))];
        const Vec3 expected = Hrtf::directionFromAngles(r.azimuthDeg * kDeg, r.elevationDeg * kDeg);
        worst = std::max(worst, length(h.direction(m) - expected));
    }
    CHECK(worst < 1e-6);
    const Vec3 left = Hrtf::directionFromAngles(90.0 * kDeg, 0.0);
    CHECK(std::fabs(left.x + 1.0) < 1e-12);
    const Vec3 up = Hrtf::directionFromAngles(0.0, 90.0 * kDeg);
    CHECK(std::fabs(up.y - 1.0) < 1e-12);
    const Vec3 ahead = Hrtf::directionFromAngles(0.0, 0.0);
    CHECK(std::fabs(ahead.z + 1.0) < 1e-12);

    // A source on the left (Segue -X) is earlier and louder in the left ear; on the right, the reverse.
    const int L = h.filterFrames();
    std::vector<float> l(static_cast<size_t>(L)), r(static_cast<size_t>(L));
    const Hrtf::Pair onLeft = h.interpolate({-1.0, 0.0, 0.0}, l.data(), r.data());
    const double ildLeft = 10.0 * std::log10(energyOf(l.data(), L) / energyOf(r.data(), L));
    const Hrtf::Pair onRight = h.interpolate({1.0, 0.0, 0.0}, l.data(), r.data());
    const double ildRight = 10.0 * std::log10(energyOf(l.data(), L) / energyOf(r.data(), L));
    INFO("ITD left " << onLeft.itdFrames() << " right " << onRight.itdFrames() << " ILD left " << ildLeft
                     << " dB, right " << ildRight << " dB");
    CHECK(onLeft.itdFrames() > 25.0); // about 0.62 ms
    CHECK(onLeft.delayLeftFrames < 2.0);
    CHECK(onRight.itdFrames() < -25.0);
    CHECK(ildLeft > 8.0); // about 12 dB
    CHECK(ildRight < -8.0);
    // KEMAR's "normal pinna" set is symmetric: the mirror image has the opposite ITD and ILD.
    CHECK(std::fabs(onLeft.itdFrames() + onRight.itdFrames()) < 1e-4); // positions are float degrees
    CHECK(std::fabs(ildLeft + ildRight) < 1e-6);
}

TEST_CASE("At a measured direction the interpolated filter and delays are the measured ones",
          "[spatial][hrtf]") {
    const Hrtf& h = kemar();
    const int L = h.filterFrames();
    std::vector<float> l(static_cast<size_t>(L)), r(static_cast<size_t>(L));
    double worstTap = 0.0, worstDelay = 0.0;
    for (int m = 0; m < h.measurementCount(); ++m) {
        const Hrtf::Pair p = h.interpolate(h.direction(m), l.data(), r.data());
        worstDelay = std::max({worstDelay, std::fabs(p.delayLeftFrames - h.delayFrames(m, Ear::Left)),
                               std::fabs(p.delayRightFrames - h.delayFrames(m, Ear::Right))});
        for (int ear = 0; ear < 2; ++ear) {
            const float* measured = h.alignedFilter(m, Ear(ear), 0);
            const std::vector<float>& got = ear == 0 ? l : r;
            float peak = 0.0f;
            for (int n = 0; n < L; ++n)
                peak = std::max(peak, std::fabs(measured[n]));
            for (int n = 0; n < L; ++n)
                worstTap = std::max(worstTap, std::fabs(double(got[size_t(n)]) - measured[n]) / peak);
        }
    }
    INFO("worst tap error " << worstTap << " of the peak, worst delay error " << worstDelay << " frames");
    CHECK(worstTap <= 1e-6);
    CHECK(worstDelay <= 1e-9);
}

TEST_CASE("Interpolation is continuous and keeps the energy of the measured neighbours", "[spatial][hrtf]") {
    const Hrtf& h = kemar();
    const int L = h.filterFrames();
    std::vector<float> l(static_cast<size_t>(L)), r(static_cast<size_t>(L)), pl(static_cast<size_t>(L)),
        pr(static_cast<size_t>(L));
    // Energy: each ear's filter has the barycentric mean of its three measurements' energies.
    std::mt19937 random(7);
    std::uniform_real_distribution<double> az(-180.0, 180.0), z(-1.0, 1.0);
    double worstEnergy = 0.0;
    for (int i = 0; i < 500; ++i) {
        const Vec3 d = Hrtf::directionFromAngles(az(random) * kDeg, std::asin(z(random)));
        const HrtfWeights w = h.weights(d);
        double sum = 0.0;
        for (const double x : w.weight) {
            CHECK(x >= 0.0);
            sum += x;
        }
        CHECK(std::fabs(sum - 1.0) < 1e-12);
        h.interpolate(d, l.data(), r.data());
        for (int ear = 0; ear < 2; ++ear) {
            double expected = 0.0;
            for (int k = 0; k < 3; ++k)
                expected += w.weight[size_t(k)] * h.alignedEnergy(w.measurement[size_t(k)], Ear(ear), 0);
            const double got = energyOf(ear == 0 ? l.data() : r.data(), L);
            worstEnergy = std::max(worstEnergy, std::fabs(got / expected - 1.0));
        }
    }
    INFO("worst relative energy error " << worstEnergy);
    CHECK(worstEnergy < 1e-5);

    // Continuity: azimuth sweeps in 0.05 degree steps at four elevations (one below the measured range)
    // change no tap by more than 1 % of the filter's peak and no delay by more than 0.03 frame per step.
    double worstTapStep = 0.0, worstDelayStep = 0.0;
    for (const double elevation : {0.0, 25.0, -35.0, -65.0}) {
        Hrtf::Pair previous =
            h.interpolate(Hrtf::directionFromAngles(-180.0 * kDeg, elevation * kDeg), pl.data(), pr.data());
        for (int step = 1; step <= 7200; ++step) {
            const double a = -180.0 + 0.05 * step;
            const Hrtf::Pair p =
                h.interpolate(Hrtf::directionFromAngles(a * kDeg, elevation * kDeg), l.data(), r.data());
            float peak = 0.0f;
            for (int n = 0; n < L; ++n)
                peak = std::max({peak, std::fabs(l[size_t(n)]), std::fabs(r[size_t(n)])});
            for (int n = 0; n < L; ++n)
                worstTapStep = std::max({worstTapStep, std::fabs(double(l[size_t(n)] - pl[size_t(n)])) / peak,
                                         std::fabs(double(r[size_t(n)] - pr[size_t(n)])) / peak});
            worstDelayStep =
                std::max({worstDelayStep, std::fabs(p.delayLeftFrames - previous.delayLeftFrames),
                          std::fabs(p.delayRightFrames - previous.delayRightFrames)});
            previous = p;
            std::swap(l, pl);
            std::swap(r, pr);
        }
    }
    INFO("worst tap step " << worstTapStep << " of the peak, worst delay step " << worstDelayStep
                           << " frames");
    CHECK(worstTapStep < 0.01);   // measured 0.0043
    CHECK(worstDelayStep < 0.03); // measured 0.015
}

TEST_CASE("Resampled to 44.1 and 96 kHz, the ITD in seconds is the 48 kHz one", "[spatial][hrtf]") {
    const Hrtf& h48 = kemar();
    auto h44 = Hrtf::load(kKemarSofa, {.sampleRate = 44100, .filterFrames = 88});
    auto h96 = Hrtf::load(kKemarSofa, {.sampleRate = 96000, .filterFrames = 192});
    REQUIRE(h44);
    REQUIRE(h96);
    std::vector<float> l(192), r(192);
    for (const double azimuth : {30.0, 90.0, 135.0, -60.0}) {
        const Vec3 d = Hrtf::directionFromAngles(azimuth * kDeg, 0.0);
        const double itd48 = h48.interpolate(d, l.data(), r.data()).itdFrames() / 48000.0;
        const double itd44 = (*h44)->interpolate(d, l.data(), r.data()).itdFrames() / 44100.0;
        const double itd96 = (*h96)->interpolate(d, l.data(), r.data()).itdFrames() / 96000.0;
        INFO("azimuth " << azimuth << ": ITD " << itd44 * 1e6 << " / " << itd48 * 1e6 << " / " << itd96 * 1e6
                        << " us at 44.1 / 48 / 96 kHz");
        // Onsets are found at each rate's own samples: within half a 44.1 kHz sample (11 us).
        CHECK(std::fabs(itd44 - itd48) < 0.5 / 44100.0);
        CHECK(std::fabs(itd96 - itd48) < 0.5 / 44100.0);
    }
}

TEST_CASE("Aligned filters are the data's HRIRs from their start, at every phase (h(t) = g(t - d))",
          "[spatial][hrtf]") {
    // Filter phase p, tap n = h(n - p / 16 + d + removed delay): the raw HRIR read at that time by the
    // tests' own double-precision sinc (64 zero crossings), compared over the 64 taps.
    const reference::RawSofa raw = reference::readRawSofa(kKemarSofa);
    for (const int rate : {44100, 48000}) {
        auto loaded = Hrtf::load(kKemarSofa, {.sampleRate = rate, .filterFrames = 64});
        REQUIRE(loaded);
        const Hrtf& h = **loaded;
        double worstDb = -300.0;
        for (int m = 0; m < h.measuredCount(); m += 7) {
            const reference::RawMeasurement& r = raw.measurements[size_t(h.sofaIndex(m))];
            for (int ear = 0; ear < 2; ++ear)
                for (const int phase : {0, 5, 15}) {
                    const float* taps = h.alignedFilter(m, Ear(ear), phase);
                    double error = 0.0, signal = 0.0;
                    for (int n = 0; n < 64; ++n) {
                        const double t =
                            n - phase / 16.0 + h.delayFrames(m, Ear(ear)) + h.removedDelayFrames();
                        const double expected = reference::sincAt(r.ear[ear], t * 44100.0 / rate);
                        error += (taps[n] - expected) * (taps[n] - expected);
                        signal += expected * expected;
                    }
                    worstDb = std::max(worstDb, 10.0 * std::log10(error / signal));
                }
        }
        INFO(rate << " Hz: worst error " << worstDb << " dB");
        // Segue's 32-tap sinc against a 128-tap one: its passband ends at 0.4 of the source rate.
        CHECK(worstDb < -40.0); // measured: -47 dB (44.1 kHz), -48 dB (48 kHz)
    }
}

TEST_CASE("Bad SOFA files and settings are refused with the file named", "[spatial][hrtf]") {
    const std::string dir = test::makeTempDir("hrtf-bad");
    const auto refused = [](const std::string& path, ErrorCode code, const std::string& words,
                            HrtfConfig config = {}) {
        auto loaded = Hrtf::load(path, config);
        REQUIRE_FALSE(loaded);
        INFO(loaded.error().describe());
        CHECK(loaded.error().code == code);
        CHECK(loaded.error().message.find(path) != std::string::npos);
        CHECK(loaded.error().message.find(words) != std::string::npos);
    };
    refused(dir + "/missing.sofa", ErrorCode::FileNotFound, "no such SOFA file");
    refused(dir, ErrorCode::FileUnreadable, "a directory");
    test::writeBytes(dir + "/text.sofa", "this is not a SOFA file\n");
    refused(dir + "/text.sofa", ErrorCode::UnsupportedFormat, "not a SOFA file");
    test::writeBytes(dir + "/empty.sofa", "");
    refused(dir + "/empty.sofa", ErrorCode::UnsupportedFormat, "libmysofa error");
    // The real file cut after 64 KiB: HDF5's header is there, the data is not.
    {
        std::ifstream in(kKemarSofa, std::ios::binary);
        std::string bytes(65536, '\0');
        in.read(bytes.data(), std::streamsize(bytes.size()));
        REQUIRE(in.gcount() == 65536);
        test::writeBytes(dir + "/cut.sofa", bytes);
        auto loaded = Hrtf::load(dir + "/cut.sofa", {});
        REQUIRE_FALSE(loaded);
        INFO(loaded.error().describe());
        CHECK(loaded.error().message.find(dir + "/cut.sofa") != std::string::npos);
        CHECK(loaded.error().message.find("libmysofa error") != std::string::npos);
    }
    refused(kKemarSofa, ErrorCode::InvalidArgument, "filterFrames 60",
            {.sampleRate = 48000, .filterFrames = 60});
    refused(kKemarSofa, ErrorCode::InvalidArgument, "sampleRate 4000",
            {.sampleRate = 4000, .filterFrames = 64});
}
