// org.segue.compressor: gain reduction of the static curve at a stated threshold and ratio, the latency
// equal to the lookahead (declared and measured), and a limiter that keeps peaks under its threshold.
#include "BuiltinTestSupport.h"

#include <numbers>

using namespace segue;
using namespace segue::test;

namespace {

std::vector<std::vector<float>> sineInput(double hz, double peakDb, size_t frames) {
    std::vector<std::vector<float>> in(2, std::vector<float>(frames));
    const double a = std::pow(10.0, peakDb / 20.0);
    for (size_t i = 0; i < frames; ++i)
        in[0][i] = in[1][i] = float(a * std::sin(2.0 * std::numbers::pi * hz * double(i) / 48000.0));
    return in;
}

} // namespace

TEST_CASE("compressor: 12 dB over a -20 dB threshold at 4:1 comes out 9 dB lower, within 0.5 dB",
          "[plugins][builtin][compressor]") {
    ActiveBuiltin b = activeBuiltin("org.segue.compressor", {{"threshold_db", -20.0},
                                                             {"ratio", 4.0},
                                                             {"knee_db", 0.0},
                                                             {"attack_ms", 1.0},
                                                             {"release_ms", 100.0},
                                                             {"lookahead_ms", 5.0}});
    const auto out = b.runner->run(sineInput(1000.0, -8.0, 48000), 128);
    const double outPeakDb = toDb(peakOf(out[0], 24000));
    INFO("output peak " << outPeakDb << " dBFS");
    CHECK(std::fabs(outPeakDb - (-8.0 - 9.0)) < 0.5);
    // Below the threshold nothing changes (-26 dBFS in, -26 out).
    ActiveBuiltin quiet =
        activeBuiltin("org.segue.compressor", {{"threshold_db", -20.0}, {"ratio", 4.0}, {"knee_db", 0.0}});
    const auto q = quiet.runner->run(sineInput(1000.0, -26.0, 24000), 128);
    CHECK(std::fabs(toDb(peakOf(q[0], 12000)) - (-26.0)) < 0.01);
}

TEST_CASE("compressor: the latency is the lookahead, declared and measured",
          "[plugins][builtin][compressor]") {
    for (auto [rate, lookaheadMs, frames] :
         {std::tuple{48000.0, 5.0, 240u}, std::tuple{96000.0, 10.0, 960u}, std::tuple{44100.0, 0.0, 0u}}) {
        ActiveBuiltin b = activeBuiltin("org.segue.compressor", {{"lookahead_ms", lookaheadMs}}, rate);
        INFO(rate << " Hz, lookahead " << lookaheadMs << " ms");
        CHECK(b.instance->latencyFrames() == frames);
        std::vector<std::vector<float>> in(2, std::vector<float>(4096, 0.0f));
        in[0][0] = in[1][0] = 0.01f; // below the threshold: passes at unity gain
        const auto out = b.runner->run(in, 64);
        CHECK(out[0][frames] == 0.01f);
        CHECK(peakOf(out[0], 0, frames) == 0.0);
        CHECK(peakOf(out[0], frames + 1) == 0.0);
    }
}

TEST_CASE("compressor: the limiter keeps every peak under its threshold", "[plugins][builtin][compressor]") {
    ActiveBuiltin b = activeBuiltin("org.segue.compressor", {{"mode", 1.0},
                                                             {"threshold_db", -6.0},
                                                             {"attack_ms", 2.0},
                                                             {"lookahead_ms", 2.0},
                                                             {"release_ms", 50.0}});
    // A quiet sine with loud bursts every 100 ms.
    auto in = sineInput(440.0, -20.0, 48000);
    for (size_t i = 0; i < in[0].size(); ++i)
        if ((i / 480) % 10 == 5) in[0][i] = in[1][i] = in[0][i] * 10.0f; // 0 dBFS bursts
    const auto out = b.runner->run(in, 128);
    const double peakDb = toDb(peakOf(out[0]));
    INFO("output peak " << peakDb << " dBFS");
    CHECK(peakDb <= -6.0 + 1e-3);
    CHECK(peakDb > -7.0); // and it does not over-limit
}
