// org.segue.sampler: zones chosen by key and velocity, playback at the key's pitch, loops at the loop
// points, the release, and a bad zone map rejected with the old zones kept.
#include "BuiltinTestSupport.h"
#include "TestSupport.h"

using namespace segue;
using namespace segue::test;

namespace {

// Distinct values (a permutation-like sequence), so a frame tells which file position it came from.
std::vector<float> marked(size_t frames) {
    std::vector<float> x(frames);
    for (size_t i = 0; i < frames; ++i)
        x[i] = float(double((i * 7919) % 10007) / 10007.0 - 0.5);
    return x;
}

std::vector<float> play(ActiveBuiltin& b, int key, int velocity, size_t frames, size_t noteOffAt = SIZE_MAX) {
    builtin::OfflineRunner& r = *b.runner;
    std::vector<float> y;
    r.midi(0, 0x90, uint8_t(key), uint8_t(velocity));
    for (size_t done = 0; done < frames; done += 256) {
        if (noteOffAt >= done && noteOffAt < done + 256)
            r.midi(uint32_t(noteOffAt - done), 0x80, uint8_t(key), 0);
        r.process(256);
        y.insert(y.end(), r.out(0).begin(), r.out(0).begin() + 256);
    }
    return y;
}

} // namespace

TEST_CASE("sampler: plays the zone at the key's pitch and loops between the loop points",
          "[plugins][builtin][sampler]") {
    const std::string dir = makeTempDir("sampler-loop");
    const std::vector<float> sample = marked(4000);
    writeWav(dir + "/marked.wav", sample, 1, 48000);
    const std::string zones =
        R"({"base_dir": ")" + dir + R"(", "zones": [{"file": "marked.wav", "root_key": 60,
        "loop_start": 1000, "loop_end": 3000}]})";
    ActiveBuiltin b = activeBuiltin("org.segue.sampler", {{"attack_s", 0.0}, {"velocity_to_amp", 0.0}},
                                    48000.0, 256, builtin::samplerState(zones));
    // At the root key: frame n is file frame n, then 1000 + (n - 1000) mod 2000 once past the loop end.
    const std::vector<float> y = play(b, 60, 100, 9000);
    size_t mismatches = 0, firstMismatch = SIZE_MAX;
    for (size_t n = 0; n < 9000; ++n) {
        const size_t at = n < 3000 ? n : 1000 + (n - 1000) % 2000;
        if (y[n] != sample[at] && mismatches++ == 0) firstMismatch = n;
    }
    INFO("first mismatch at frame " << firstMismatch);
    CHECK(mismatches == 0);
    // An octave up it reads every second frame (step 2), wrapping at the same loop points.
    b.runner->midi(0, 0xB0, 120, 0); // all sound off
    b.runner->process(1);
    const std::vector<float> up = play(b, 72, 100, 4000);
    mismatches = 0;
    for (size_t n = 0; n < 4000; ++n) {
        size_t at = 2 * n;
        if (at >= 3000) at = 1000 + (at - 1000) % 2000;
        if (up[n] != sample[at] && mismatches++ == 0) firstMismatch = n;
    }
    INFO("octave up: first mismatch at frame " << firstMismatch);
    CHECK(mismatches == 0);
}

TEST_CASE("sampler: key and velocity zones select the file, and the release falls 80 dB in release_s",
          "[plugins][builtin][sampler]") {
    const std::string dir = makeTempDir("sampler-zones");
    for (auto [name, value] : {std::pair{"low", 0.1f}, std::pair{"high", 0.2f}, std::pair{"hard", 0.3f}})
        writeWav(dir + "/" + name + ".wav", std::vector<float>(48000, value), 1, 48000);
    const std::string zones = R"({"base_dir": ")" + dir + R"(", "zones": [
        {"file": "hard.wav", "lo_key": 60, "hi_key": 127, "lo_vel": 100, "hi_vel": 127, "root_key": 60},
        {"file": "high.wav", "lo_key": 60, "hi_key": 127, "root_key": 60},
        {"file": "low.wav", "lo_key": 0, "hi_key": 59, "root_key": 48}]})";
    ActiveBuiltin b =
        activeBuiltin("org.segue.sampler", {{"attack_s", 0.0}, {"velocity_to_amp", 0.0}, {"release_s", 0.1}},
                      48000.0, 256, builtin::samplerState(zones));
    for (auto [key, velocity, expected] :
         {std::tuple{64, 50, 0.2f}, std::tuple{64, 120, 0.3f}, std::tuple{40, 127, 0.1f}}) {
        const std::vector<float> y = play(b, key, velocity, 512, 256);
        INFO("key " << key << " velocity " << velocity);
        CHECK(y[100] == expected);
        // Released at frame 256: 50 ms later (half of release_s) the level is 40 dB down.
        std::vector<float> tail;
        for (int i = 0; i < 30; ++i) {
            b.runner->process(256);
            tail.insert(tail.end(), b.runner->out(0).begin(), b.runner->out(0).begin() + 256);
        }
        // Frame 256 + 2400 is index 2400 - 256 of `tail` (which starts at frame 512 of the note).
        CHECK(std::fabs(toDb(tail[2400 - 256] / expected) - (-40.0)) < 0.5);
        CHECK(peakOf(tail, 4800) == 0.0); // ended after 0.1 s (-80 dB)
    }
}

TEST_CASE("sampler: a bad zone map is rejected and the zones that played stay",
          "[plugins][builtin][sampler]") {
    const std::string dir = makeTempDir("sampler-bad");
    writeWav(dir + "/one.wav", std::vector<float>(4800, 0.25f), 1, 48000);
    ActiveBuiltin b =
        activeBuiltin("org.segue.sampler", {{"attack_s", 0.0}, {"velocity_to_amp", 0.0}}, 48000.0, 256,
                      builtin::samplerState(R"({"zones": [{"file": ")" + dir + R"(/one.wav"}]})"));
    for (const std::string& bad : std::vector<std::string>{
             R"({"zones": [{"file": "/no/such/file.wav"}]})", R"({"zones": [{"file": 3}]})",
             R"({"zones": [{"file": "one.wav", "lo_key": 200}]})", R"({"zones": )",
             R"({"zones": [{"file": ")" + dir + R"(/one.wav", "loop_start": 10, "loop_end": 99999}]})"}) {
        INFO(bad);
        CHECK(!b.instance->loadState(builtin::samplerState(bad)));
    }
    const std::vector<float> y = play(b, 60, 100, 512);
    CHECK(y[10] == 0.25f);
    // The saved state carries the zone map; save, load, save gives the same bytes.
    Result<std::string> saved = b.instance->saveState();
    REQUIRE(saved);
    CHECK(saved->find("one.wav") != std::string::npos);
    REQUIRE(b.instance->loadState(*saved));
    Result<std::string> again = b.instance->saveState();
    REQUIRE(again);
    CHECK(*again == *saved);
}

TEST_CASE("sampler: without zones it plays its built-in A4", "[plugins][builtin][sampler]") {
    ActiveBuiltin b = activeBuiltin("org.segue.sampler", {});
    const std::vector<float> y = play(b, 69, 127, 48000);
    // Upward zero crossings over the looped part: 440 per second.
    int crossings = 0;
    for (size_t i = 24001; i < 48000; ++i)
        crossings += (y[i - 1] < 0.0f && y[i] >= 0.0f) ? 1 : 0;
    CHECK(std::abs(crossings - 220) <= 1);
}
