// org.segue.chorus: finite output whose frequency the modulated delay moves by the Doppler amount
// (f x 2 pi rate depth), and none without depth.
#include "BuiltinTestSupport.h"

#include <numbers>

using namespace segue;
using namespace segue::test;

namespace {

// Frequencies from the upward zero crossings of x (linear interpolation), one per window of `window` frames.
std::vector<double> frequencies(const std::vector<float>& x, size_t from, size_t window) {
    std::vector<double> crossings;
    for (size_t i = from + 1; i < x.size(); ++i)
        if (x[i - 1] < 0.0f && x[i] >= 0.0f)
            crossings.push_back(double(i - 1) + x[i - 1] / double(x[i - 1] - x[i]));
    std::vector<double> f;
    for (size_t a = 0; a + 1 < crossings.size();) {
        size_t b = a;
        while (b + 1 < crossings.size() && crossings[b + 1] - crossings[a] <= double(window))
            ++b;
        if (b == a) break;
        f.push_back(48000.0 * double(b - a) / (crossings[b] - crossings[a]));
        a = b;
    }
    return f;
}

} // namespace

TEST_CASE("chorus: output is finite and frequency-modulated by the Doppler amount",
          "[plugins][builtin][chorus]") {
    // Wet only, 1 Hz, 2.5 ms depth: the delay's slope peaks at 2 pi x 1 x 0.0025 = 0.0157, so a 1 kHz input
    // comes out between 984.3 and 1015.7 Hz.
    std::vector<std::vector<float>> in(2, std::vector<float>(96000));
    for (size_t i = 0; i < in[0].size(); ++i)
        in[0][i] = in[1][i] = float(0.5 * std::sin(2.0 * std::numbers::pi * 1000.0 * double(i) / 48000.0));
    for (double depth : {2.5, 0.0}) {
        ActiveBuiltin b = activeBuiltin(
            "org.segue.chorus", {{"mix", 1.0}, {"rate_hz", 1.0}, {"depth_ms", depth}, {"delay_ms", 10.0}});
        const auto out = b.runner->run(in, 256);
        for (const auto& channel : out)
            for (float v : channel)
                REQUIRE(std::isfinite(v));
        CHECK(peakOf(out[0]) < 0.55);
        const std::vector<double> f = frequencies(out[0], 4800, 960);
        REQUIRE(f.size() > 50);
        const auto [lo, hi] = std::minmax_element(f.begin(), f.end());
        INFO("depth " << depth << " ms: " << *lo << " .. " << *hi << " Hz");
        if (depth > 0.0) {
            CHECK(*lo < 1000.0 - 12.0);
            CHECK(*lo > 1000.0 - 17.0);
            CHECK(*hi > 1000.0 + 12.0);
            CHECK(*hi < 1000.0 + 17.0);
            // The two channels' LFOs are 90 degrees apart: the outputs differ.
            CHECK(peakOf([&] {
                      std::vector<float> d(out[0].size());
                      for (size_t i = 0; i < d.size(); ++i)
                          d[i] = out[0][i] - out[1][i];
                      return d;
                  }()) > 0.05);
        } else {
            CHECK(*hi - *lo < 0.5);
        }
    }
}
