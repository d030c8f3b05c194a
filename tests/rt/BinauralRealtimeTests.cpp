// The binaural renderer on the audio thread: setTarget() and render() of 64 voices over a moving sweep
// make no allocation, free, lock or I/O (counted by Interpose.cpp while t_insideRender is set).
#include "Interpose.h"

#include "segue/core/Threading.h"
#include "segue/core/spatial/BinauralRenderer.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

using namespace segue;
using namespace segue::spatial;
using namespace segue::test;

TEST_CASE("Binaural setTarget and render allocate nothing and take no lock", "[rt][binaural]") {
    auto hrtf = Hrtf::load("/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa", {});
    REQUIRE(hrtf);
    std::vector<BinauralRenderer> voices(64);
    for (BinauralRenderer& v : voices)
        REQUIRE(v.prepare(*hrtf));
    std::vector<float> in(512), left(512, 0.0f), right(512, 0.0f);
    for (size_t n = 0; n < in.size(); ++n)
        in[n] = float(std::sin(0.05 * double(n)));
    const auto before = RenderCallCounts::now();
    {
        ScopedAudioThread audio;
        detail::t_insideRender = true;
        for (int block = 0; block < 40; ++block)
            for (size_t v = 0; v < voices.size(); ++v) {
                for (int grid = 0; grid < 512; grid += 128) {
                    const double azimuth = 0.01 * (block * 4 + grid / 128) + double(v);
                    voices[v].setTarget({-std::sin(azimuth), 0.2, -std::cos(azimuth)}, 0.2 + 0.02 * double(v),
                                        128);
                    voices[v].render(in.data() + grid, left.data() + grid, right.data() + grid, 128);
                }
                if (block == 20) voices[v].reset();
            }
        detail::t_insideRender = false;
    }
    const auto after = RenderCallCounts::now();
    CHECK(after.allocations - before.allocations == 0);
    CHECK(after.frees - before.frees == 0);
    CHECK(after.locks - before.locks == 0);
    CHECK(after.io - before.io == 0);
    double energy = 0.0;
    for (size_t n = 0; n < left.size(); ++n)
        energy += double(left[n]) * left[n] + double(right[n]) * right[n];
    CHECK(energy > 1.0); // the voices really rendered
}
