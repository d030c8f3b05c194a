// 3D voices and listeners in the engine (core/src/engine/Spatial*.cpp, EngineSpatial.cpp), each rendered
// and compared with a formula written out here again: OpenAL's distance models and cones, the layout's
// pan gains, the one-pole low-pass, and the propagation delay of a fly-by (Doppler.h's closed form).
#include "EngineTestUtil.h"

#include "engine/EngineImpl.h"

#include "dsp/SignalAnalysis.h"
#include "segue/core/spatial/Doppler.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>

using namespace segue;
using namespace segue::test;
using spatial::DistanceModel;
using spatial::Vec3;

namespace {

constexpr int kRate = 48000;
constexpr double kC = spatial::kSpeedOfSoundMetresPerSecond;

EngineConfig spatialConfig(int channels, int block = 512) {
    return EngineConfig{.sampleRate = kRate,
                        .blockFrames = block,
                        .outputChannels = channels,
                        .voiceCapacity = 16,
                        .commandQueueCapacity = 1024,
                        .commandOverflowCapacity = 4096,
                        .eventQueueCapacity = 1024};
}

std::vector<float> constant(int64_t frames, float value = 0.5f) {
    return std::vector<float>(size_t(frames), value);
}

// A point at `azimuthDeg` (positive left) and `distance` from the default listener (at the origin, looking
// down -Z), at height `height`.
Vec3 around(double azimuthDeg, double distance, double height = 0.0) {
    const double a = azimuthDeg * std::numbers::pi / 180.0;
    return {-distance * std::sin(a), height, -distance * std::cos(a)};
}

Voice3D still(const Vec3& position, DistanceModel model = DistanceModel::None) {
    Voice3D d;
    d.position = position;
    d.distanceModel = model;
    d.dopplerFactor = 0.0;
    return d;
}

// OpenAL 1.1's distance models, written out again (d distance, r reference, m max, k rolloff).
double openAlGain(DistanceModel model, double d, double r, double m, double k) {
    const bool clamped = model == DistanceModel::InverseClamped || model == DistanceModel::LinearClamped ||
                         model == DistanceModel::ExponentClamped;
    if (clamped) d = std::min(std::max(d, r), m);
    double g = 1.0;
    switch (model) {
    case DistanceModel::None:
        g = 1.0;
        break;
    case DistanceModel::Inverse:
    case DistanceModel::InverseClamped: {
        const double denominator = r + k * (d - r); // OpenAL leaves the gain alone when it is not positive
        g = denominator > 0.0 ? r / denominator : 1.0;
        break;
    }
    case DistanceModel::Linear:
    case DistanceModel::LinearClamped:
        g = 1.0 - k * (d - r) / (m - r);
        break;
    case DistanceModel::Exponent:
    case DistanceModel::ExponentClamped:
        g = std::pow(d / r, -k);
        break;
    }
    return std::min(1.0, std::max(0.0, g));
}

double maxAbsDifference(const std::vector<float>& out, int channels, int channel, int64_t from, int64_t to,
                        double expected) {
    double worst = 0.0;
    for (int64_t i = from; i < to; ++i)
        worst = std::max(worst, std::fabs(double(out[size_t(i * channels + channel)]) - expected));
    return worst;
}

// |H| of y += a (x - y) at `hz`.
double onePoleMagnitude(double a, double hz) {
    const std::complex<double> z = std::polar(1.0, -2.0 * std::numbers::pi * hz / kRate);
    return std::abs(a / (1.0 - (1.0 - a) * z));
}

} // namespace

TEST_CASE("A still emitter's rendered gain is OpenAL's for every distance model at 20 distances",
          "[engine][spatial]") {
    const double distances[20] = {0.5,  1.0,  1.9,  2.0,  2.5,  3.0,  4.0,  5.0,  7.0,  10.0,
                                  13.0, 17.0, 20.0, 25.0, 30.0, 35.0, 39.9, 40.0, 50.0, 80.0};
    const spatial::DistanceParams params{.referenceDistance = 2.0, .maxDistance = 40.0, .rolloff = 1.5};
    for (const DistanceModel model :
         {DistanceModel::None, DistanceModel::Inverse, DistanceModel::InverseClamped, DistanceModel::Linear,
          DistanceModel::LinearClamped, DistanceModel::Exponent, DistanceModel::ExponentClamped}) {
        EngineConfig config = spatialConfig(1);
        config.virtualThresholdDb = -std::numeric_limits<double>::infinity(); // measure every level
        auto engine = makeEngine(config);
        const SoundHandle dc = loadSamples(*engine, constant(4096), 1, kRate);
        for (const double d : distances) {
            Voice3D desc = still(around(37.0, d), model);
            desc.distance = params;
            const int64_t start = engine->renderedFrames();
            const VoiceHandle voice = engine->play(dc, {.startFrame = start, .spatial = desc});
            REQUIRE(voice.valid());
            const auto out = renderFrames(*engine, 256);
            REQUIRE(engine->stop(voice));
            renderFrames(*engine, 64);
            const double expected = 0.5 * openAlGain(model, d, 2.0, 40.0, 1.5);
            INFO(spatial::toString(model)
                 << " at " << d << " m: expected " << expected << ", found " << out[100]);
            REQUIRE(maxAbsDifference(out, 1, 0, 0, 256, expected) <= 1e-6 * std::max(1.0, expected) + 1e-7);
        }
    }
}

TEST_CASE("A cone's rendered gain follows OpenAL's cone at 10 angles", "[engine][spatial]") {
    auto engine = makeEngine(spatialConfig(1));
    const SoundHandle dc = loadSamples(*engine, constant(4096), 1, kRate);
    const spatial::Cone cone{.innerAngleDeg = 60.0, .outerAngleDeg = 200.0, .outerGain = 0.25};
    for (const double angle : {0.0, 15.0, 29.0, 31.0, 45.0, 60.0, 75.0, 95.0, 101.0, 170.0}) {
        // The emitter 3 m in front, pointing `angle` away from the listener (which is along +Z from it).
        const double a = angle * std::numbers::pi / 180.0;
        Voice3D desc = still({0.0, 0.0, -3.0});
        desc.direction = {std::sin(a), 0.0, std::cos(a)};
        desc.cone = cone;
        const VoiceHandle voice = engine->play(dc, {.startFrame = engine->renderedFrames(), .spatial = desc});
        const auto out = renderFrames(*engine, 256);
        REQUIRE(engine->stop(voice));
        renderFrames(*engine, 64);
        const double inner = 30.0, outer = 100.0;
        const double gain = angle <= inner   ? 1.0
                            : angle >= outer ? 0.25
                                             : 1.0 + (angle - inner) / (outer - inner) * (0.25 - 1.0);
        INFO("angle " << angle << ": expected " << 0.5 * gain << ", found " << out[100]);
        REQUIRE(maxAbsDifference(out, 1, 0, 0, 256, 0.5 * gain) <= 1e-6);
    }
}

TEST_CASE("Stereo channel gains are the layout's panGainsDouble, height projected away",
          "[engine][spatial]") {
    const spatial::SpeakerLayout& stereo = spatial::speakerLayout(spatial::Layout::Stereo);
    auto engine = makeEngine(spatialConfig(2));
    const SoundHandle dc = loadSamples(*engine, constant(4096), 1, kRate);
    for (const double spread : {0.0, 0.3}) {
        for (const double azimuth : {0.0, 10.0, -20.0, 29.0, 45.0, -75.0, 100.0, -135.0, 170.0, -179.0}) {
            Voice3D desc = still(around(azimuth, 4.0, 2.0));
            desc.spread = spread;
            const VoiceHandle voice =
                engine->play(dc, {.startFrame = engine->renderedFrames(), .spatial = desc});
            const auto out = renderFrames(*engine, 128);
            REQUIRE(engine->stop(voice));
            renderFrames(*engine, 64);
            double pan[2];
            spatial::panGainsDouble(stereo, azimuth * std::numbers::pi / 180.0, spread, pan);
            INFO("azimuth " << azimuth << " spread " << spread);
            REQUIRE(maxAbsDifference(out, 2, 0, 0, 128, 0.5 * pan[0]) <= 1e-6);
            REQUIRE(maxAbsDifference(out, 2, 1, 0, 128, 0.5 * pan[1]) <= 1e-6);
        }
    }
    // A listener turned to look down +X: a source at +X is straight ahead, one at -Z is on its left.
    REQUIRE(engine->setListener(0, {}, {}, {1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}).ok());
    for (const auto& [position, azimuth] : std::vector<std::pair<Vec3, double>>{
             {{5.0, 0.0, 0.0}, 0.0}, {{5.0, 0.0, -2.0}, std::atan2(2.0, 5.0)}}) {
        const VoiceHandle voice =
            engine->play(dc, {.startFrame = engine->renderedFrames() + 512, .spatial = still(position)});
        const auto out = renderFrames(*engine, 1024);
        REQUIRE(engine->stop(voice));
        renderFrames(*engine, 64);
        double pan[2];
        spatial::panGainsDouble(stereo, azimuth, 0.0, pan);
        REQUIRE(maxAbsDifference(out, 2, 0, 512, 1024, 0.5 * pan[0]) <= 1e-6);
        REQUIRE(maxAbsDifference(out, 2, 1, 512, 1024, 0.5 * pan[1]) <= 1e-6);
    }
}

TEST_CASE("A stereo source is mixed down to mono before it is panned", "[engine][spatial]") {
    auto engine = makeEngine(spatialConfig(2));
    std::vector<float> wide(2 * 4096);
    for (size_t i = 0; i < wide.size(); i += 2) {
        wide[i] = 0.6f;
        wide[i + 1] = 0.2f;
    }
    const SoundHandle sound = loadSamples(*engine, wide, 2, kRate);
    REQUIRE(engine->play(sound, {.startFrame = 0, .spatial = still(around(-12.0, 3.0))}).valid());
    const auto out = renderFrames(*engine, 512);
    double pan[2];
    spatial::panGainsDouble(spatial::speakerLayout(spatial::Layout::Stereo), -12.0 * std::numbers::pi / 180.0,
                            0.0, pan);
    REQUIRE(maxAbsDifference(out, 2, 0, 0, 512, 0.4 * pan[0]) <= 1e-6);
    REQUIRE(maxAbsDifference(out, 2, 1, 0, 512, 0.4 * pan[1]) <= 1e-6);
}

TEST_CASE("A streamed 3D voice with doppler renders exactly as the same sound in memory",
          "[engine][spatial]") {
    const std::string dir = makeTempDir("spatial-stream");
    writeWav(dir + "/hum.wav", sine(220.0, kRate, kRate * 3, 1, 0.4), 1, kRate);
    const auto render = [&](StreamMode mode) {
        EngineConfig config = spatialConfig(2);
        config.renderMode = RenderMode::Offline;
        auto engine = makeEngine(config);
        auto sound = engine->loadSound(dir + "/hum.wav", {.stream = mode});
        REQUIRE(sound.ok());
        Voice3D desc;
        desc.position = {-30.0, 0.0, -4.0};
        desc.velocity = {30.0, 0.0, 0.0};
        REQUIRE(engine->play(*sound, {.startFrame = 100, .spatial = desc}).valid());
        return renderFrames(*engine, kRate * 2, 777);
    };
    const auto memory = render(StreamMode::Memory), streamed = render(StreamMode::Stream);
    double energy = 0.0;
    for (const float x : memory)
        energy += double(x) * x;
    REQUIRE(energy > 10.0);
    REQUIRE(std::memcmp(memory.data(), streamed.data(), memory.size() * sizeof(float)) == 0);
}

TEST_CASE("A fly-by's pitch is within 0.1 cent of the propagation-delay curve every 10 ms",
          "[engine][spatial][doppler]") {
    // A 1 kHz emitter passing 5 m in front of the listener at 40 m/s, from 100 m left to 100 m right.
    auto engine = makeEngine(spatialConfig(1));
    const SoundHandle tone = loadSamples(*engine, sine(1000.0, kRate, int64_t(kRate) * 6, 1, 0.5), 1, kRate);
    const Vec3 p0{-100.0, 0.0, -5.0}, velocity{40.0, 0.0, 0.0};
    Voice3D desc;
    desc.position = p0;
    desc.velocity = velocity;
    desc.distanceModel = DistanceModel::None;
    desc.dopplerFactor = 1.0;
    REQUIRE(engine->play(tone, {.startFrame = 0, .spatial = desc}).valid());
    const int64_t frames = int64_t(kRate) * 53 / 10;
    const auto out = renderFrames(*engine, frames);
    // The analytic emission time (seconds from the start) of what is heard at t (seconds).
    const auto emitted = [&](double t) { return spatial::emissionTimeConstantVelocity({}, p0, velocity, t); };

    // Silence until the first sound arrives: its travel time from p0.
    int64_t first = 0;
    while (first < frames && out[size_t(first)] == 0.0f)
        ++first;
    const double arrival = length(p0) / kC * kRate;
    INFO("first sound at frame " << first << ", analytic arrival " << arrival);
    REQUIRE(std::fabs(double(first) - arrival) <= 1.0);

    // Upward zero crossings (linear interpolation); the source's phase is 2 pi 1000 te, so at each one
    // 1000 te(t) is a whole number.
    std::vector<double> crossings;
    for (int64_t n = first + 1; n < frames; ++n) {
        const float a = out[size_t(n - 1)], b = out[size_t(n)];
        if (a < 0.0f && b >= 0.0f) crossings.push_back(double(n - 1) + double(a) / double(a - b));
    }
    REQUIRE(crossings.size() > 4500);
    double worstCycles = 0.0;
    for (const double t : crossings) {
        const double cycles = 1000.0 * emitted(t / kRate);
        worstCycles = std::max(worstCycles, std::fabs(cycles - std::round(cycles)));
    }
    // Pitch every 10 ms: cycles over time between the first and last crossing of each window, against the
    // analytic emission times there.
    double worstCents = 0.0, lowest = 1e9, highest = 0.0;
    int windows = 0;
    size_t c = 0;
    for (int64_t w = first + 480; w + 480 <= frames; w += 480) {
        while (c < crossings.size() && crossings[c] < double(w))
            ++c;
        size_t last = c;
        while (last + 1 < crossings.size() && crossings[last + 1] < double(w + 480))
            ++last;
        if (last <= c + 1) continue;
        const double t0 = crossings[c] / kRate, t1 = crossings[last] / kRate;
        const double measured = double(last - c) / (t1 - t0);
        const double analytic = 1000.0 * (emitted(t1) - emitted(t0)) / (t1 - t0);
        worstCents = std::max(worstCents, std::fabs(1200.0 * std::log2(measured / analytic)));
        lowest = std::min(lowest, analytic);
        highest = std::max(highest, analytic);
        ++windows;
    }
    INFO("windows " << windows << ", worst pitch error " << worstCents << " cent, worst phase error "
                    << worstCycles << " cycles, pitch from " << lowest << " Hz to " << highest << " Hz");
    REQUIRE(windows > 490);
    REQUIRE(1200.0 * std::log2(highest / lowest) > 350.0); // the pass really sweeps the pitch
    REQUIRE(worstCents < 0.1);
    REQUIRE(worstCycles < 0.001); // and the read position is the emission time itself (no drift)
}

TEST_CASE("A still emitter's sound arrives after its travel time, scaled by the doppler factor",
          "[engine][spatial][doppler]") {
    for (const double factor : {1.0, 2.0, 0.5}) {
        auto engine = makeEngine(spatialConfig(1));
        const SoundHandle dc = loadSamples(*engine, constant(8192), 1, kRate);
        Voice3D desc = still({0.0, 0.0, -5.0});
        desc.dopplerFactor = factor;
        REQUIRE(engine->play(dc, {.startFrame = 1001, .spatial = desc}).valid());
        const auto out = renderFrames(*engine, 6000, 333);
        int64_t first = 0;
        while (out[size_t(first)] == 0.0f)
            ++first;
        const double delay = factor * 5.0 / kC * kRate;
        INFO("factor " << factor << ": delay " << delay << " frames, first sound at " << first);
        REQUIRE(first == 1001 + int64_t(std::ceil(delay)));
        REQUIRE(maxAbsDifference(out, 1, 0, first + 3, 6000, 0.5) <= 1e-6);
    }
}

TEST_CASE("Doppler factor 0 reads exactly as a 2D voice, however the emitter moves",
          "[engine][spatial][doppler]") {
    const auto render = [](bool spatial) {
        auto engine = makeEngine(spatialConfig(1));
        const SoundHandle tone = loadSamples(*engine, sine(440.0, 44100, 44100, 1, 0.4), 1, 44100);
        PlayParams params{.pitchSemitones = 1.5,
                          .loop = LoopMode::Loop,
                          .loopStartFrame = 300,
                          .loopEndFrame = 20000,
                          .startFrame = 77,
                          .fadeIn = {1000, FadeCurve::EqualPower},
                          .interpolation = InterpolationTier::Sinc};
        if (spatial) {
            Voice3D desc;
            desc.position = {3.0, 1.0, -4.0};
            desc.velocity = {-80.0, 0.0, 20.0};
            desc.distanceModel = DistanceModel::None;
            desc.dopplerFactor = 0.0;
            params.spatial = desc;
        }
        const VoiceHandle voice = engine->play(tone, params);
        engine->setVoicePitch(voice, -2.0, 5000, 7000);
        if (spatial) {
            REQUIRE(engine->setVoiceEmitter(voice, {10.0, 0.0, 1.0}, {0.0, 0.0, -50.0}, {}, 9001).ok());
            REQUIRE(engine
                        ->setListener(0, {1.0, 0.0, 0.0}, {5.0, 0.0, 0.0}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0},
                                      15000)
                        .ok());
        }
        return renderFrames(*engine, 30000, 479);
    };
    const auto flat = render(false), moving = render(true);
    REQUIRE(flat.size() == moving.size());
    REQUIRE(std::memcmp(flat.data(), moving.data(), flat.size() * sizeof(float)) == 0);
}

TEST_CASE("Each emitter is heard by its nearest enabled listener", "[engine][spatial]") {
    const spatial::SpeakerLayout& stereo = spatial::speakerLayout(spatial::Layout::Stereo);
    auto engine = makeEngine(spatialConfig(2));
    const SoundHandle dc = loadSamples(*engine, constant(48000), 1, kRate);
    REQUIRE(engine->setListener(1, {100.0, 0.0, 0.0}, {}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0}, 0).ok());
    REQUIRE(engine->enableListener(1, 0).ok());
    Voice3D nearOne = still({97.0, 0.0, -10.0}, DistanceModel::InverseClamped);
    nearOne.distance = {1.0, 1000.0, 1.0};
    Voice3D nearZero = still({-3.0, 0.0, -8.0}, DistanceModel::InverseClamped);
    nearZero.distance = {1.0, 1000.0, 1.0};
    REQUIRE(engine->play(dc, {.startFrame = 0, .spatial = nearOne}).valid());
    const VoiceHandle second = engine->play(dc, {.startFrame = 0, .spatial = nearZero});
    // Expected (left, right) of an emitter at `offset` from a listener looking down -Z.
    const auto expect = [&](const Vec3& offset) {
        const double d = length(offset);
        double pan[2];
        spatial::panGainsDouble(stereo, std::atan2(-offset.x, -offset.z), 0.0, pan);
        return std::pair<double, double>{0.5 / d * pan[0], 0.5 / d * pan[1]};
    };
    const auto one = expect({-3.0, 0.0, -10.0}), zero = expect({-3.0, 0.0, -8.0});
    // Disabled at 4800: the first voice moves to listener 0, with a dip to silence at the next grid point.
    REQUIRE(engine->disableListener(1, 4800).ok());
    REQUIRE(engine->stop(second, {}, 4800));
    const auto out = renderFrames(*engine, 9600);
    REQUIRE(maxAbsDifference(out, 2, 0, 0, 4800, one.first + zero.first) <= 1e-6);
    REQUIRE(maxAbsDifference(out, 2, 1, 0, 4800, one.second + zero.second) <= 1e-6);
    REQUIRE(out[4864 * 2] == 0.0f); // the dip: silent at the grid point where the listener changes
    REQUIRE(out[4864 * 2 + 1] == 0.0f);
    const auto fromZero = expect({97.0, 0.0, -10.0});
    REQUIRE(maxAbsDifference(out, 2, 0, 4928, 9600, fromZero.first) <= 1e-6);
    REQUIRE(maxAbsDifference(out, 2, 1, 4928, 9600, fromZero.second) <= 1e-6);
    // No listener enabled: silent, and virtual at the next virtual-voice grid point.
    REQUIRE(engine->disableListener(0, 9600).ok());
    const auto quiet = renderFrames(*engine, 4800);
    REQUIRE(maxAbsDifference(quiet, 2, 0, 64, 4800, 0.0) == 0.0);
    REQUIRE(engine->stats().virtualVoices == 1);
    // Enabled again: heard again, from listener 0.
    REQUIRE(engine->enableListener(0, 14400).ok());
    const auto back = renderFrames(*engine, 4800);
    REQUIRE(maxAbsDifference(back, 2, 1, 512, 4800, fromZero.second) <= 1e-6);
    REQUIRE(engine->stats().virtualVoices == 0);
}

TEST_CASE("Occlusion and obstruction ramp the gain in dB and close the low-pass", "[engine][spatial]") {
    auto engine = makeEngine(spatialConfig(1));
    const SoundHandle dc = loadSamples(*engine, constant(48000), 1, kRate);
    Voice3D desc = still({0.0, 0.0, -2.0});
    desc.occlusionResponse.occludedLowpassHz = 0.0; // gain only, first
    desc.occlusionResponse.obstructedLowpassHz = 0.0;
    const VoiceHandle voice = engine->play(dc, {.startFrame = 0, .spatial = desc});
    REQUIRE(engine->setVoiceOcclusion(voice, 1.0, 0.0, 3200, 5120).ok());
    REQUIRE(engine->setVoiceOcclusion(voice, 1.0, 1.0, 12800, 0).ok());
    const auto out = renderFrames(*engine, 16000);
    REQUIRE(maxAbsDifference(out, 1, 0, 0, 3200, 0.5) <= 1e-7);
    // Linear in dB: half-way at the grid point half-way through the ramp, -18 dB after it.
    REQUIRE(out[3200 + 2560] == Approx(0.5 * dbToLinear(-9.0)).epsilon(1e-6));
    REQUIRE(maxAbsDifference(out, 1, 0, 8320, 12800, 0.5 * dbToLinear(-18.0)) <= 1e-6);
    REQUIRE(maxAbsDifference(out, 1, 0, 12864, 16000, 0.5 * dbToLinear(-27.0)) <= 1e-6);

    // The low-pass: a 4 kHz tone fully occluded (1 kHz), and one behind a cone's outer low-pass (500 Hz).
    const auto level = [&](double toneHz, const Voice3D& d) {
        auto e = makeEngine(spatialConfig(1));
        const SoundHandle tone = loadSamples(*e, sine(toneHz, kRate, kRate, 1, 0.5), 1, kRate);
        REQUIRE(e->play(tone, {.startFrame = 0, .spatial = d}).valid());
        const auto rendered = renderFrames(*e, 24000);
        return dsp::fitSine(rendered.data() + 12000, 12000, toneHz / kRate).amplitude;
    };
    Voice3D occluded = still({0.0, 0.0, -2.0});
    occluded.occlusion = 1.0;
    const double a1k = 1.0 - std::exp(-2.0 * std::numbers::pi * 1000.0 / kRate);
    REQUIRE(level(4000.0, occluded) ==
            Approx(0.5 * dbToLinear(-18.0) * onePoleMagnitude(a1k, 4000.0)).epsilon(1e-4));
    Voice3D behind = still({0.0, 0.0, -2.0});
    behind.direction = {0.0, 0.0, -1.0}; // pointing away from the listener
    behind.cone = {.innerAngleDeg = 90.0, .outerAngleDeg = 180.0, .outerGain = 1.0};
    behind.coneOuterLowpassHz = 500.0;
    const double a500 = 1.0 - std::exp(-2.0 * std::numbers::pi * 500.0 / kRate);
    REQUIRE(level(2000.0, behind) == Approx(0.5 * onePoleMagnitude(a500, 2000.0)).epsilon(1e-4));
    // Obstruction half-way: -4.5 dB and the coefficient half-way from 1 to 3 kHz's.
    Voice3D obstructed = still({0.0, 0.0, -2.0});
    obstructed.obstruction = 0.5;
    const double a3k = 1.0 - std::exp(-2.0 * std::numbers::pi * 3000.0 / kRate);
    REQUIRE(level(6000.0, obstructed) ==
            Approx(0.5 * dbToLinear(-4.5) * onePoleMagnitude(1.0 - 0.5 * (1.0 - a3k), 6000.0)).epsilon(1e-4));
}

TEST_CASE("A fly-by's gains ramp per sample between grid points: no zipper", "[engine][spatial]") {
    auto engine = makeEngine(spatialConfig(2));
    const SoundHandle dc = loadSamples(*engine, constant(kRate * 3), 1, kRate);
    Voice3D desc;
    desc.position = {-40.0, 0.0, -3.0};
    desc.velocity = {40.0, 0.0, 0.0};
    desc.distance = {1.0, 100.0, 1.0};
    REQUIRE(engine->play(dc, {.startFrame = 0, .spatial = desc}).valid());
    const auto out = renderFrames(*engine, kRate * 2);
    // After the first sound: the largest change from one sample to the next is the slope of a ramp, not
    // the step a grid interval's change would make if the gains were held between grid points.
    for (int channel = 0; channel < 2; ++channel) {
        double perSample = 0.0, perInterval = 0.0, lowest = 1.0, highest = 0.0;
        for (int64_t i = 10000; i + kSpatialGridFrames < kRate * 2; ++i) {
            const double x = out[size_t(i * 2 + channel)];
            perSample = std::max(perSample, std::fabs(double(out[size_t((i + 1) * 2 + channel)]) - x));
            perInterval = std::max(
                perInterval, std::fabs(double(out[size_t((i + kSpatialGridFrames) * 2 + channel)]) - x));
            lowest = std::min(lowest, x);
            highest = std::max(highest, x);
        }
        INFO("channel " << channel << ": largest step " << perSample
                        << ", largest change over a grid interval " << perInterval);
        REQUIRE(highest - lowest > 0.1);                                      // it moves
        REQUIRE(perSample <= 1.5 * perInterval / double(kSpatialGridFrames)); // and moves smoothly
    }
}

TEST_CASE("A voice attenuated below the virtual threshold by distance turns virtual and keeps time",
          "[engine][spatial]") {
    // Approaching at 40 m/s from 60 m; beyond 50 m the clamped linear model gives 0.
    const auto render = [](double thresholdDb, int64_t& virtualFrames, int& virtualEarly) {
        EngineConfig config = spatialConfig(1);
        config.virtualThresholdDb = thresholdDb;
        auto engine = makeEngine(config);
        const SoundHandle tone = loadSamples(*engine, sine(1000.0, kRate, kRate * 3, 1, 0.5), 1, kRate);
        Voice3D desc;
        desc.position = {0.0, 0.0, -60.0};
        desc.velocity = {0.0, 0.0, 40.0};
        desc.distanceModel = DistanceModel::LinearClamped;
        desc.distance = {1.0, 50.0, 1.0};
        desc.dopplerFactor = 1.0;
        REQUIRE(engine->play(tone, {.startFrame = 0, .spatial = desc}).valid());
        auto out = renderFrames(*engine, 4800);
        virtualEarly = engine->stats().virtualVoices;
        const auto rest = renderFrames(*engine, 72000 - 4800);
        out.insert(out.end(), rest.begin(), rest.end());
        virtualFrames = engine->stats().virtualVoiceFrames;
        return out;
    };
    int64_t virtualFrames = 0, referenceVirtualFrames = 0;
    int virtualEarly = 0, referenceEarly = 0;
    const auto out = render(-80.0, virtualFrames, virtualEarly);
    const auto reference =
        render(-std::numeric_limits<double>::infinity(), referenceVirtualFrames, referenceEarly);
    REQUIRE(virtualEarly == 1);
    REQUIRE(referenceEarly == 0);
    REQUIRE(virtualFrames > 10000);
    // Once audible, the voice plays what the never-virtual one plays: the same read position.
    double worst = 0.0, energy = 0.0;
    for (size_t i = 0; i < out.size(); ++i) {
        worst = std::max(worst, std::fabs(double(out[i]) - double(reference[i])));
        energy += double(reference[i]) * reference[i];
    }
    INFO("largest difference " << worst);
    REQUIRE(energy > 100.0);
    REQUIRE(worst < 1e-5);
}

TEST_CASE("A 3D play waiting for its sound takes its emitter and occlusion updates", "[engine][spatial]") {
    auto engine = makeEngine(spatialConfig(1));
    const std::string dir = makeTempDir("spatial-async");
    writeWav(dir + "/dc.wav", constant(9600), 1, kRate);
    detail::Loader& loader = *engine->implForTesting().loader;
    loader.holdDecodesForTesting(true);
    const SoundHandle sound = engine->loadSoundAsync(dir + "/dc.wav");
    Voice3D desc = still({0.0, 0.0, -1.0}, DistanceModel::Inverse);
    const VoiceHandle voice = engine->play(sound, {.startFrame = 4800, .spatial = desc});
    REQUIRE(voice.valid());
    REQUIRE(engine->usage().deferredPlays == 1);
    REQUIRE(engine->setVoiceEmitter(voice, {0.0, 0.0, -4.0}, {}, {}).ok()); // 1/4
    REQUIRE(engine->setVoiceOcclusion(voice, 0.5, 0.0).ok());               // -9 dB
    loader.holdDecodesForTesting(false);
    REQUIRE(engine->waitForSound(sound).ok());
    engine->update();
    const auto out = renderFrames(*engine, 9600);
    REQUIRE(maxAbsDifference(out, 1, 0, 0, 4800, 0.0) == 0.0);
    // (after the low-pass of half occlusion has settled on the step)
    REQUIRE(maxAbsDifference(out, 1, 0, 4900, 9600, 0.5 * 0.25 * dbToLinear(-9.0)) <= 1e-6);
}

namespace {

// A scene of moving 3D voices driven by framed commands: a fly-by, a circling emitter updated with its
// velocities, one updated with positions only, a stereo source, doppler factors 0, 1 and 2, cones,
// occlusion ramps, spread, pitch ramps, a second listener and a voice that goes virtual and returns.
std::vector<float> renderMovingScene(int blockFrames, int callFrames) {
    EngineConfig config = spatialConfig(2, blockFrames);
    auto engine = makeEngine(config);
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 44100, 44100 * 2, 1, 0.3), 1, 44100);
    const SoundHandle wide = loadSamples(*engine, sine(330.0, kRate, kRate * 2, 2, 0.3), 2, kRate);
    REQUIRE(engine->setListener(1, {30.0, 0.0, 0.0}, {}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0}, 0).ok());

    Voice3D flyBy;
    flyBy.position = {-60.0, 0.0, -5.0};
    flyBy.velocity = {40.0, 0.0, 0.0};
    flyBy.direction = {1.0, 0.0, 0.0};
    flyBy.cone = {.innerAngleDeg = 90.0, .outerAngleDeg = 240.0, .outerGain = 0.3};
    flyBy.coneOuterLowpassHz = 800.0;
    engine->play(tone, {.gainDb = -3.0, .loop = LoopMode::Loop, .startFrame = 0, .spatial = flyBy});

    Voice3D circling;
    circling.position = {8.0, 0.0, 0.0};
    circling.spread = 0.3;
    circling.distanceModel = DistanceModel::Exponent;
    const VoiceHandle circle = engine->play(tone, {.loop = LoopMode::Loop,
                                                   .startFrame = 100,
                                                   .interpolation = InterpolationTier::Sinc,
                                                   .spatial = circling});
    for (int k = 1; k < 70; ++k) {
        const double a = 0.1 * k, w = 0.1 * kRate / 800.0; // radians per second
        REQUIRE(engine
                    ->setVoiceEmitter(circle, {8.0 * std::cos(a), 0.0, -8.0 * std::sin(a)},
                                      {-8.0 * w * std::sin(a), 0.0, -8.0 * w * std::cos(a)}, {},
                                      100 + 800 * k)
                    .ok());
    }
    REQUIRE(engine->setVoiceOcclusion(circle, 0.8, 0.3, 15013, 4000).ok());

    Voice3D jumpy;
    jumpy.position = {-5.0, 1.0, -5.0};
    jumpy.dopplerFactor = 2.0;
    const VoiceHandle hop =
        engine->play(wide, {.startFrame = 333, .interpolation = InterpolationTier::Linear, .spatial = jumpy});
    for (int k = 1; k < 60; ++k)
        REQUIRE(
            engine->setVoiceEmitter(hop, {-5.0 + 0.2 * k, 1.0, -5.0 + 0.1 * (k % 7)}, {}, {}, 333 + 733 * k)
                .ok());

    Voice3D flat;
    flat.position = {2.0, 0.0, -2.0};
    flat.velocity = {0.0, 0.0, -30.0};
    flat.dopplerFactor = 0.0;
    const VoiceHandle plain =
        engine->play(tone, {.pitchSemitones = 2.0, .startFrame = 5000, .spatial = flat});
    engine->setVoicePitch(plain, -3.0, 9000, 6000);

    Voice3D far;
    far.position = {0.0, 0.0, -300.0};
    far.distanceModel = DistanceModel::LinearClamped;
    far.distance = {1.0, 100.0, 1.0};
    const VoiceHandle away = engine->play(tone, {.loop = LoopMode::Loop, .startFrame = 200, .spatial = far});
    REQUIRE(engine->setVoiceEmitter(away, {0.0, 0.0, -20.0}, {0.0, 0.0, 10.0}, {}, 30011).ok());

    REQUIRE(
        engine->setListener(0, {0.0, 0.0, 0.0}, {0.0, 0.0, -3.0}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0}, 20011)
            .ok());
    REQUIRE(engine->enableListener(1, 25000).ok());
    REQUIRE(engine->setListener(0, {0.0, 0.0, -0.5}, {}, {1.0, 0.0, -1.0}, {0.0, 1.0, 0.0}, 40000).ok());
    REQUIRE(engine->disableListener(1, 45000).ok());
    engine->stop(hop, {2000, FadeCurve::Linear}, 50000);
    engine->stopAll({1500, FadeCurve::EqualPower}, 56000);
    return renderFrames(*engine, 60000, callFrames);
}

} // namespace

TEST_CASE("Moving 3D voices render bit-identically at any block size", "[engine][spatial][determinism]") {
    const auto reference = renderMovingScene(512, 512);
    double energy = 0.0;
    for (const float x : reference)
        energy += double(x) * x;
    REQUIRE(energy > 50.0);
    for (const auto& [block, call] :
         std::vector<std::pair<int, int>>{{1, 1}, {64, 64}, {479, 479}, {4096, 4096}, {512, 333}}) {
        INFO("block " << block << ", render calls of " << call);
        const auto out = renderMovingScene(block, call);
        REQUIRE(out.size() == reference.size());
        size_t first = 0;
        while (first < out.size() && out[first] == reference[first])
            ++first;
        INFO("first difference at sample " << first);
        REQUIRE(first == out.size());
    }
}

TEST_CASE("3D calls name what is wrong", "[engine][spatial]") {
    auto engine = makeEngine(spatialConfig(2));
    const SoundHandle dc = loadSamples(*engine, constant(4800), 1, kRate);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const VoiceHandle voice = engine->play(dc, {.spatial = still({0.0, 0.0, -1.0})});
    const VoiceHandle flat = engine->play(dc, {});
    REQUIRE(voice.valid());

    const auto fails = [](const Result<void>& r, ErrorCode code, const std::string& part) {
        REQUIRE_FALSE(r.ok());
        INFO(r.error().describe());
        REQUIRE(r.error().code == code);
        REQUIRE(r.error().message.find(part) != std::string::npos);
    };
    fails(engine->setVoiceEmitter(voice, {nan, 0.0, 0.0}, {}, {}), ErrorCode::InvalidArgument,
          "setVoiceEmitter: position: expected finite components, found (nan, 0, 0)");
    fails(engine->setVoiceEmitter(voice, {}, {0.0, INFINITY, 0.0}, {}), ErrorCode::InvalidArgument,
          "velocity");
    fails(engine->setVoiceEmitter(flat, {}, {}, {}), ErrorCode::InvalidArgument, "is a 2D voice");
    fails(engine->setVoiceEmitter(VoiceHandle{999}, {}, {}, {}), ErrorCode::NotFound,
          "voice 999 is not live");
    fails(engine->setVoiceOcclusion(voice, 1.5, 0.0), ErrorCode::InvalidArgument,
          "setVoiceOcclusion: occlusion: expected 0 .. 1, found 1.5");
    fails(engine->setVoiceOcclusion(voice, 0.0, nan), ErrorCode::InvalidArgument, "obstruction");
    fails(engine->setListener(4, {}, {}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0}), ErrorCode::InvalidArgument,
          "setListener: listener index: expected 0 .. 3, found 4");
    fails(engine->setListener(0, {}, {}, {}, {0.0, 1.0, 0.0}), ErrorCode::InvalidArgument,
          "forward: expected a non-zero vector");
    fails(engine->setListener(0, {}, {}, {0.0, 2.0, 0.0}, {0.0, 1.0, 0.0}), ErrorCode::InvalidArgument,
          "are parallel");
    fails(engine->setListener(0, {}, {}, {0.0, 0.0, -1.0}, {0.0, nan, 0.0}), ErrorCode::InvalidArgument,
          "up");
    fails(engine->enableListener(-1), ErrorCode::InvalidArgument, "enableListener: listener index");
    fails(engine->disableListener(kMaxListeners), ErrorCode::InvalidArgument,
          "disableListener: listener index");

    // An invalid description: validate() says why, play() refuses it.
    Voice3D bad = still({});
    bad.distance.maxDistance = 0.5;
    fails(validate(bad), ErrorCode::InvalidArgument, "spatial.distance: max_distance");
    bad = still({0.0, nan, 0.0});
    fails(validate(bad), ErrorCode::InvalidArgument, "spatial.position");
    bad = still({});
    bad.dopplerFactor = -1.0;
    fails(validate(bad), ErrorCode::InvalidArgument, "spatial.dopplerFactor: expected 0 .. 10, found -1");
    bad = still({});
    bad.cone.outerGain = 2.0;
    fails(validate(bad), ErrorCode::InvalidArgument, "spatial.cone: outer_gain");
    const int64_t rejected = engine->stats().voicesRejected;
    REQUIRE_FALSE(engine->play(dc, {.spatial = bad}).valid());
    REQUIRE(engine->stats().voicesRejected == rejected + 1);

    // A voice that has ended: NotFound once the control thread has heard of its end.
    renderFrames(*engine, 9600);
    engine->update();
    REQUIRE_FALSE(engine->voiceLive(voice));
    fails(engine->setVoiceEmitter(voice, {}, {}, {}), ErrorCode::NotFound, "is not live");
    fails(engine->setVoiceOcclusion(voice, 0.5, 0.5), ErrorCode::NotFound, "is not live");
}
