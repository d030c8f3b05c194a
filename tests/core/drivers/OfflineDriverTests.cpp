// renderOffline in an output layout: the file carries the layout's channel mask, and downmixTo folds
// every block by ITU-R BS.775 before the figures and the file see it (checked against the formula on a
// 5.1 render whose six channels all carry different signals).
#include "../engine/EngineTestUtil.h"

#include "segue/core/Drivers.h"

#include <cmath>
#include <fstream>
#include <iterator>

using namespace segue;
using namespace segue::test;

namespace {

constexpr double k = 0.70710678118654752; // BS.775's 0.7071

// A stateless test insert: channel c becomes (c + 1) / 4 times the left input, the sign alternating per
// channel, so each of the six carries a signal of its own level.
class FillNode final : public Node {
public:
    Result<void> prepare(const NodePrepare&) override { return {}; }
    ProcessStatus process(const ProcessContext& context) noexcept override {
        for (int k = 0; k < context.frames; ++k) {
            const float x = context.inputs[0][k];
            for (int c = context.channels - 1; c >= 0; --c)
                context.outputs[c][k] = x * float(c + 1) / 4.0f * (c % 2 ? -1.0f : 1.0f);
        }
        return ProcessStatus::Continue;
    }
    void reset() noexcept override {}
    const char* typeName() const noexcept override { return "test-fill"; }
};

std::unique_ptr<Engine> surroundEngine() {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 479,
                              .outputChannels = 6,
                              .outputLayout = spatial::Layout::Surround51,
                              .renderMode = RenderMode::Offline});
    REQUIRE(engine->setInserts(engine->masterBus(), {std::make_shared<FillNode>()}).ok());
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 24000, 1, 0.5), 1, 48000);
    engine->play(tone, {.pan = -0.4});
    return engine;
}

DecodedAudio renderToFile(const std::string& path, const OfflineRenderOptions& base, RenderSummary& summary) {
    auto engine = surroundEngine();
    OfflineRenderOptions options = base;
    options.outputPath = path;
    options.writer.sampleFormat = SampleFormat::Float32;
    options.seconds = 0.5;
    auto rendered = renderOffline(*engine, nullptr, options);
    if (!rendered) FAIL(rendered.error().message);
    summary = *rendered;
    auto decoded = decodeAudioFile(path, AudioLimits{.maxChannels = 8});
    if (!decoded) FAIL(decoded.error().message);
    return std::move(*decoded);
}

uint32_t channelMaskOf(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
    REQUIRE(bytes.size() > 44);
    REQUIRE(uint8_t(bytes[20]) == 0xFE); // WAVE_FORMAT_EXTENSIBLE, fmt chunk first
    uint32_t mask = 0;
    for (int i = 3; i >= 0; --i)
        mask = mask << 8 | uint8_t(bytes[40 + size_t(i)]);
    return mask;
}

} // namespace

TEST_CASE("renderOffline: a 5.1 render writes its mask, and downmixTo folds it by BS.775, LFE dropped",
          "[drivers][layout][downmix]") {
    const std::string dir = makeTempDir("offline-layout");
    RenderSummary surroundSummary, stereoSummary, lfeSummary, monoSummary;
    const DecodedAudio surround = renderToFile(dir + "/surround.wav", {}, surroundSummary);
    REQUIRE(surround.info.channels == 6);
    CHECK(surroundSummary.channels == 6);
    CHECK(channelMaskOf(dir + "/surround.wav") == 0x60F);
    const int64_t frames = surround.info.frames;
    REQUIRE(frames == 24000);
    const float* x = surround.samples.data();
    double lfeEnergy = 0.0, surroundEnergy = 0.0;
    for (int64_t f = 0; f < frames; ++f) {
        lfeEnergy += double(x[f * 6 + 3]) * x[f * 6 + 3];
        surroundEnergy += double(x[f * 6 + 5]) * x[f * 6 + 5];
    }
    REQUIRE(lfeEnergy > 100.0); // every channel really carries signal
    REQUIRE(surroundEnergy > 100.0);

    OfflineRenderOptions stereo;
    stereo.downmixTo = spatial::Layout::Stereo;
    const DecodedAudio folded = renderToFile(dir + "/stereo.wav", stereo, stereoSummary);
    REQUIRE(folded.info.channels == 2);
    REQUIRE(folded.info.frames == frames);
    CHECK(stereoSummary.channels == 2);
    CHECK(channelMaskOf(dir + "/stereo.wav") == 0x3);
    OfflineRenderOptions withLfe = stereo;
    withLfe.downmix.lfeGainLinear = 0.5;
    const DecodedAudio lfe = renderToFile(dir + "/lfe.wav", withLfe, lfeSummary);
    OfflineRenderOptions mono;
    mono.downmixTo = spatial::Layout::Mono;
    const DecodedAudio one = renderToFile(dir + "/mono.wav", mono, monoSummary);
    REQUIRE(one.info.channels == 1);
    CHECK(channelMaskOf(dir + "/mono.wav") == 0x4);

    double worst = 0.0, peak = 0.0;
    for (int64_t f = 0; f < frames; ++f) {
        const float* s = x + f * 6; // L R C LFE Ls Rs
        const double left = s[0] + k * s[2] + k * s[4], right = s[1] + k * s[2] + k * s[5];
        const double m = k * s[0] + k * s[1] + s[2] + 0.5 * s[4] + 0.5 * s[5];
        const float* y = folded.samples.data() + f * 2;
        const float* z = lfe.samples.data() + f * 2;
        worst = std::max({worst, std::fabs(y[0] - left), std::fabs(y[1] - right),
                          std::fabs(z[0] - (left + 0.5 * s[3])), std::fabs(z[1] - (right + 0.5 * s[3])),
                          std::fabs(one.samples[size_t(f)] - m)});
        peak = std::max(peak, std::fabs(left));
    }
    CHECK(worst < 1e-6);
    // The summary measures what was written: the downmix's peak, not the 5.1 render's.
    CHECK(stereoSummary.peak == Approx(peak).margin(1e-6));
    CHECK(stereoSummary.peak != Approx(surroundSummary.peak).margin(1e-3));
}

TEST_CASE("renderOffline: a downmix to more channels than the engine's is refused before anything is written",
          "[drivers][layout][downmix]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .outputChannels = 1});
    OfflineRenderOptions options;
    options.outputPath = makeTempDir("offline-layout-refused") + "/x.wav";
    options.downmixTo = spatial::Layout::Stereo;
    options.seconds = 0.1;
    auto refused = renderOffline(*engine, nullptr, options);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().code == ErrorCode::InvalidArgument);
    CHECK(refused.error().message ==
          "downmix from mono to stereo: expected a target with at most the source's 1 "
          "channels (a downmix, not an upmix)");
    CHECK_FALSE(std::ifstream(options.outputPath).good());
    CHECK(engine->renderedFrames() == 0);
}
