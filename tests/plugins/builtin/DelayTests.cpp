// org.segue.delay: echoes at exactly the delay's frame, feedback repeats, and a tempo-synced delay of
// 60 / bpm x the note's length in quarter notes.
#include "BuiltinTestSupport.h"

using namespace segue;
using namespace segue::test;

TEST_CASE("delay: the first echo is the input exactly, delay frames later, and feedback repeats it",
          "[plugins][builtin][delay]") {
    ActiveBuiltin b = activeBuiltin(
        "org.segue.delay", {{"time_ms", 10.0}, {"feedback", 0.5}, {"mix", 1.0}, {"damping_hz", 20000.0}});
    std::vector<std::vector<float>> in(2, std::vector<float>(2048, 0.0f));
    in[0][0] = 1.0f;
    in[1][0] = -0.5f;
    const std::vector<std::vector<float>> out = b.runner->run(in, 100);
    // 10 ms at 48 kHz = 480 frames.
    CHECK(out[0][480] == 1.0f);
    CHECK(out[1][480] == -0.5f);
    CHECK(peakOf(out[0], 0, 480) == 0.0);
    CHECK(peakOf(out[0], 481, 960) == 0.0);
    // The second echo starts at 960 with half the energy of the first (the damping lowpass has unit DC gain).
    CHECK(out[0][959] == 0.0f);
    CHECK(out[0][960] > 0.0f);
    double sum = 0.0;
    for (size_t i = 960; i < 1440; ++i)
        sum += out[0][i];
    CHECK(std::fabs(sum - 0.5) < 1e-4);
}

TEST_CASE("delay: synced to the transport's tempo, 1/8 at 90 bpm is 16000 frames",
          "[plugins][builtin][delay]") {
    // 60 / 90 s per quarter note x 0.5 = 1/3 s = 16000 frames at 48 kHz; 1/4d at 100 bpm: 0.9 s = 43200.
    for (auto [sync, bpm, frames] :
         {std::tuple{7.0, 90.0, size_t(16000)}, std::tuple{3.0, 100.0, size_t(43200)}}) {
        ActiveBuiltin b = activeBuiltin("org.segue.delay", {{"sync", sync}, {"mix", 1.0}, {"feedback", 0.0}});
        builtin::OfflineRunner& r = *b.runner;
        INFO("sync index " << sync << " at " << bpm << " bpm");
        CHECK(b.instance->valueToText(b.paramId("sync"), sync) == (sync == 7.0 ? "1/8" : "1/4d"));
        // A quarter second with the transport (the delay glides to the new tempo's value in 50 ms), then an
        // impulse.
        const size_t lead = 12000;
        std::vector<float> y;
        for (size_t done = 0; done < lead + frames + 1024; done += 500) {
            r.transport(0, bpm, double(done) / 48000.0 * bpm / 60.0);
            for (uint32_t c = 0; c < 2; ++c) {
                std::fill(r.in(c).begin(), r.in(c).end(), 0.0f);
                if (done == lead) r.in(c)[0] = 0.25f;
            }
            r.process(500);
            y.insert(y.end(), r.out(0).begin(), r.out(0).begin() + 500);
        }
        CHECK(y[lead + frames] == 0.25f);
        CHECK(peakOf(y, 0, lead + frames) == 0.0);
        CHECK(peakOf(y, lead + frames + 1) == 0.0);
    }
}
