// Binaural output in the engine (EngineConfig::hrtf; core/src/engine/SpatialMix.cpp, SpatialVoices.cpp):
// the direction heard (level and interaural time difference measured on the rendered ears, against the
// Hrtf), the distance model on top of the renderer, block-size independence with a moving emitter, and
// the config's errors.
#include "EngineTestUtil.h"

#include "segue/core/spatial/BinauralRenderer.h"
#include "segue/core/spatial/Hrtf.h"

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace segue;
using namespace segue::test;
using spatial::DistanceModel;
using spatial::Hrtf;
using spatial::Vec3;

namespace {

constexpr int kRate = 48000;
constexpr const char* kKemar = "/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa";

// One MIT KEMAR prepared at 48 kHz for every test here (loading resamples 710 x 2 responses).
std::shared_ptr<const spatial::Hrtf> kemar() {
    static const std::shared_ptr<const spatial::Hrtf> hrtf = [] {
        auto loaded = spatial::Hrtf::load(kKemar, spatial::HrtfConfig{.sampleRate = kRate});
        REQUIRE(loaded.ok());
        return *loaded;
    }();
    return hrtf;
}

EngineConfig binauralConfig(int block = 512) {
    return EngineConfig{.sampleRate = kRate,
                        .blockFrames = block,
                        .outputChannels = 2,
                        .hrtf = kemar(),
                        .voiceCapacity = 16,
                        .commandQueueCapacity = 1024,
                        .commandOverflowCapacity = 4096,
                        .eventQueueCapacity = 1024};
}

// White noise from a fixed LCG, in [-0.5, 0.5).
std::vector<float> noise(int64_t frames, uint32_t seed = 7) {
    std::vector<float> out(static_cast<size_t>(frames));
    for (float& x : out) {
        seed = seed * 1664525u + 1013904223u;
        x = float(double(seed >> 8) / double(1u << 24)) - 0.5f;
    }
    return out;
}

// A point at `azimuthDeg` (positive left) and `distance` from the default listener (origin, looking -Z).
Vec3 around(double azimuthDeg, double distance) {
    const double a = azimuthDeg * std::numbers::pi / 180.0;
    return {-distance * std::sin(a), 0.0, -distance * std::cos(a)};
}

Voice3D still(const Vec3& position, DistanceModel model = DistanceModel::None, double reference = 1.0) {
    Voice3D d;
    d.position = position;
    d.distanceModel = model;
    d.distance.referenceDistance = reference;
    d.dopplerFactor = 0.0;
    return d;
}

double energy(const std::vector<float>& out, int channel, int64_t from, int64_t to) {
    double sum = 0.0;
    for (int64_t i = from; i < to; ++i)
        sum += double(out[size_t(i * 2 + channel)]) * out[size_t(i * 2 + channel)];
    return sum;
}

// The lag (frames) at which the right ear best matches the left ear delayed: positive when the left ear
// hears first. Cross-correlation over [from, to), lags -maxLag .. maxLag.
int bestLag(const std::vector<float>& out, int64_t from, int64_t to, int maxLag) {
    int best = 0;
    double bestValue = -1e300;
    for (int lag = -maxLag; lag <= maxLag; ++lag) {
        double sum = 0.0;
        for (int64_t i = from; i < to; ++i)
            sum += double(out[size_t(i * 2)]) * out[size_t((i + lag) * 2 + 1)];
        if (sum > bestValue) {
            bestValue = sum;
            best = lag;
        }
    }
    return best;
}

// The ITD a renderer gives a direction (Hrtf interpolation, BinauralRenderer::itdFrames).
double hrtfItdFrames(const Vec3& direction, double distance) {
    spatial::BinauralRenderer renderer;
    REQUIRE(renderer.prepare(kemar()).ok());
    renderer.setTarget(direction, distance, 1);
    return renderer.itdFrames();
}

} // namespace

TEST_CASE("A binaural source on the left is louder and earlier in the left ear, by the Hrtf's ITD",
          "[engine][spatial][binaural]") {
    for (const double azimuth : {90.0, 45.0, -60.0}) {
        const Vec3 position = around(azimuth, 2.0); // listener frame = world frame (default listener)
        const double expected = hrtfItdFrames(position, 2.0);
        // Noise: the level difference, the cross-correlation's lag, and the ears exactly as one
        // BinauralRenderer renders the source (targets at every 64-frame grid point, as the engine gives).
        auto engine = makeEngine(binauralConfig());
        const std::vector<float> source = noise(kRate / 2);
        const SoundHandle sound = loadSamples(*engine, source, 1, kRate);
        REQUIRE(engine->play(sound, {.startFrame = 0, .spatial = still(position)}).valid());
        const auto out = renderFrames(*engine, kRate / 2);
        const double left = energy(out, 0, 1000, 20000), right = energy(out, 1, 1000, 20000);
        const double ildDb = 10.0 * std::log10(left / right);
        const int lag = bestLag(out, 1000, 20000, 60);

        spatial::BinauralRenderer alone;
        REQUIRE(alone.prepare(kemar()).ok());
        constexpr int kCompared = 64 * 312; // whole grid intervals
        std::vector<float> ears[2] = {std::vector<float>(kCompared), std::vector<float>(kCompared)};
        alone.setTarget(position, 2.0, 1);
        for (int frame = 0; frame < kCompared; frame += 64) {
            alone.setTarget(position, 2.0, 64);
            alone.render(source.data() + frame, ears[0].data() + frame, ears[1].data() + frame, 64);
        }
        double worst = 0.0;
        for (size_t i = 0; i < size_t(kCompared); ++i)
            for (int ear = 0; ear < 2; ++ear)
                worst = std::max(worst, std::fabs(double(out[i * 2 + size_t(ear)]) - ears[ear][i]));

        // An impulse: each ear's onset (the first crossing of 10% of its peak, as Hrtf.h defines it).
        auto impulseEngine = makeEngine(binauralConfig());
        std::vector<float> click(4000, 0.0f);
        click[100] = 1.0f;
        const SoundHandle clickSound = loadSamples(*impulseEngine, click, 1, kRate);
        REQUIRE(impulseEngine->play(clickSound, {.startFrame = 0, .spatial = still(position)}).valid());
        const auto response = renderFrames(*impulseEngine, 4000);
        double onset[2] = {0.0, 0.0};
        for (int ear = 0; ear < 2; ++ear) {
            double peak = 0.0;
            for (size_t i = 0; i < 4000; ++i)
                peak = std::max(peak, std::fabs(double(response[i * 2 + size_t(ear)])));
            const double threshold = Hrtf::kOnsetFraction * peak;
            for (size_t i = 1; i < 4000; ++i) {
                const double a = std::fabs(double(response[(i - 1) * 2 + size_t(ear)]));
                const double b = std::fabs(double(response[i * 2 + size_t(ear)]));
                if (b >= threshold) {
                    onset[ear] = double(i - 1) + (threshold - a) / (b - a);
                    break;
                }
            }
        }
        const double onsetItd = onset[1] - onset[0];
        INFO("azimuth " << azimuth << ": ILD " << ildDb << " dB; Hrtf ITD " << expected
                        << " frames, onset ITD " << onsetItd << " frames, cross-correlation lag " << lag
                        << " frames; engine vs one renderer " << worst);
        if (azimuth > 0.0) {
            REQUIRE(ildDb > 3.0);
            REQUIRE(lag > 0);
        } else {
            REQUIRE(ildDb < -3.0);
            REQUIRE(lag < 0);
        }
        REQUIRE(std::fabs(onsetItd - expected) <= 1.0);
        REQUIRE(worst <= 1e-6);
    }
}

TEST_CASE("Binaural distance attenuation follows the distance model within 0.01 dB",
          "[engine][spatial][binaural]") {
    // Straight ahead at the reference distance (2 m, beyond KEMAR's 1.4 m: no near-field gain) against the
    // same source further away: the energy of both ears scales by the model's gain squared.
    auto render = [](double distance) {
        auto engine = makeEngine(binauralConfig());
        const SoundHandle sound = loadSamples(*engine, noise(kRate / 4), 1, kRate);
        REQUIRE(engine
                    ->play(sound, {.startFrame = 0,
                                   .spatial = still(around(0.0, distance), DistanceModel::InverseClamped, 2.0)})
                    .valid());
        const auto out = renderFrames(*engine, kRate / 4);
        return energy(out, 0, 500, 11000) + energy(out, 1, 500, 11000);
    };
    const double reference = render(2.0);
    REQUIRE(reference > 1.0);
    for (const double distance : {3.0, 5.0, 8.0, 20.0}) {
        const double gain = 2.0 / distance; // inverse clamped, rolloff 1
        const double errorDb = 10.0 * std::log10(render(distance) / (reference * gain * gain));
        INFO("distance " << distance << " m: " << errorDb << " dB from the model");
        REQUIRE(std::fabs(errorDb) < 0.01);
    }
}

TEST_CASE("A moving binaural emitter with doppler renders bit-identically at block sizes 1, 64, 479, 4096",
          "[engine][spatial][binaural]") {
    auto render = [](int block) {
        auto engine = makeEngine(binauralConfig(block));
        const SoundHandle sound = loadSamples(*engine, noise(kRate), 1, kRate);
        Voice3D d;
        d.position = {-30.0, 1.0, -3.0};
        d.velocity = {25.0, 0.0, 0.0};
        d.dopplerFactor = 1.0;
        d.distance = {1.0, 100.0, 1.0};
        const VoiceHandle voice = engine->play(sound, {.startFrame = 17, .spatial = d});
        REQUIRE(voice.valid());
        // Updates between grid points, and a listener turning.
        REQUIRE(engine->setVoiceEmitter(voice, {-20.0, 0.0, -2.0}, {30.0, 0.0, 2.0}, {}, 9001).ok());
        REQUIRE(engine->setVoiceEmitter(voice, {5.0, -1.0, 1.0}, {20.0, 0.0, 0.0}, {}, 20037).ok());
        REQUIRE(engine->setListener(0, {}, {}, {1.0, 0.0, -1.0}, {0.0, 1.0, 0.0}, 30011).ok());
        return renderFrames(*engine, 40000, block);
    };
    const auto reference = render(1);
    double left = 0.0, right = 0.0, difference = 0.0;
    for (size_t i = 0; i < reference.size(); i += 2) {
        left += double(reference[i]) * reference[i];
        right += double(reference[i + 1]) * reference[i + 1];
        difference += std::fabs(double(reference[i]) - reference[i + 1]);
    }
    INFO("energy left " << left << ", right " << right << ", sum |L - R| " << difference);
    REQUIRE(left > 10.0);
    REQUIRE(right > 10.0);
    REQUIRE(difference > 100.0); // the ears differ: it is binaural
    for (const int block : {64, 479, 4096}) {
        const auto out = render(block);
        REQUIRE(out.size() == reference.size());
        int64_t firstDifference = -1;
        for (size_t i = 0; i < out.size() && firstDifference < 0; ++i)
            if (out[i] != reference[i]) firstDifference = int64_t(i / 2);
        INFO("block " << block << ": first differing frame " << firstDifference);
        REQUIRE(firstDifference == -1);
    }
}

TEST_CASE("Binaural 2D voices play as without an Hrtf, bit for bit", "[engine][spatial][binaural]") {
    auto render = [](std::shared_ptr<const spatial::Hrtf> hrtf) {
        EngineConfig config = binauralConfig();
        config.hrtf = std::move(hrtf);
        auto engine = makeEngine(config);
        const SoundHandle sound = loadSamples(*engine, noise(8000), 1, kRate);
        REQUIRE(engine->play(sound, {.pan = -0.4, .startFrame = 3}).valid());
        return renderFrames(*engine, 9000);
    };
    REQUIRE(render(kemar()) == render(nullptr));
}

TEST_CASE("EngineConfig::hrtf needs a stereo output and an Hrtf at the engine's rate", "[engine][binaural]") {
    EngineConfig mono = binauralConfig();
    mono.outputChannels = 1;
    auto refused = Engine::create(mono);
    REQUIRE_FALSE(refused.ok());
    INFO(refused.error().message);
    REQUIRE(refused.error().code == ErrorCode::InvalidArgument);
    REQUIRE(refused.error().message.find("EngineConfig.hrtf") != std::string::npos);
    REQUIRE(refused.error().message.find("found mono") != std::string::npos);

    EngineConfig surround = binauralConfig();
    surround.outputChannels = 6;
    surround.outputLayout = spatial::Layout::Surround51;
    refused = Engine::create(surround);
    REQUIRE_FALSE(refused.ok());
    REQUIRE(refused.error().message.find("EngineConfig.hrtf") != std::string::npos);
    REQUIRE(refused.error().message.find("found 5.1") != std::string::npos);

    EngineConfig rate = binauralConfig();
    rate.sampleRate = 44100; // the Hrtf was prepared for 48000
    refused = Engine::create(rate);
    REQUIRE_FALSE(refused.ok());
    REQUIRE(refused.error().message.find("EngineConfig.hrtf: expected an Hrtf prepared for sampleRate 44100") !=
            std::string::npos);
    REQUIRE(refused.error().message.find("48000") != std::string::npos);

    REQUIRE(Engine::create(binauralConfig()).ok());
}
