// The real-time path through PortAudio: ALSA's default device is the file plugin over the null device
// (tests/rt/asoundrc.in), so the engine's PortAudio callback runs without sound hardware and what it
// played lands in a WAV file that the test compares with an offline render of the same commands.
#include "Interpose.h"
#include "TestSupport.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Drivers.h"
#include "segue/core/Engine.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

using namespace segue;
using namespace segue::test;

namespace {

std::unique_ptr<Engine> makeToneEngine(const std::string& dir) {
    auto engine = Engine::create({.sampleRate = 48000, .blockFrames = 256, .outputChannels = 2,
                                  .renderMode = RenderMode::RealTime});
    REQUIRE(engine.ok());
    const std::string path = dir + "/tone.wav";
    if (!std::filesystem::exists(path)) writeWav(path, sine(1000.0, 48000, 48000 * 4, 1, 0.5), 1, 48000);
    auto sound = (*engine)->loadSound(path);
    REQUIRE(sound.ok());
    (*engine)->play(*sound, {.gainDb = -3.0, .pan = 0.25, .startFrame = 0});
    return std::move(*engine);
}

// The samples of a WAV file's data chunk, read as little-endian 32-bit floats.
std::vector<float> readDataChunkAsFloat(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    size_t at = 12;
    while (at + 8 <= bytes.size()) {
        uint32_t size = 0;
        std::memcpy(&size, bytes.data() + at + 4, 4);
        if (bytes.compare(at, 4, "data") == 0) {
            const size_t n = std::min<size_t>(size, bytes.size() - at - 8) / 4;
            std::vector<float> out(n);
            std::memcpy(out.data(), bytes.data() + at + 8, n * 4);
            return out;
        }
        at += 8 + size + (size & 1);
    }
    return {};
}

} // namespace

TEST_CASE("PortAudio plays the engine through ALSA's file plugin, sample for sample", "[rt][portaudio]") {
    const std::string home = std::string(SEGUE_BINARY_DIR) + "/tests/alsa-home";
    ::setenv("HOME", home.c_str(), 1); // before PortAudio first reads the ALSA configuration
    const std::string capture = home + "/capture.wav";
    std::filesystem::remove(capture);
    const std::string dir = makeTempDir("portaudio");

    auto devices = listOutputDevices();
    REQUIRE(devices.ok());
    auto engine = makeToneEngine(dir);
    const auto before = RenderCallCounts::now();
    {
        auto output = PortAudioOutput::start(*engine, {});
        REQUIRE(output.ok());
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (engine->renderedFrames() < 48000 && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        REQUIRE((*output)->callbacks() > 0);
    } // stops the stream: the file plugin finishes the WAV
    const auto after = RenderCallCounts::now();
    REQUIRE(engine->renderedFrames() >= 48000);
    // The PortAudio callback is a real audio thread: the same no-wait rule holds there.
    REQUIRE(after.allocations - before.allocations == 0);
    REQUIRE(after.locks - before.locks == 0);

    // ALSA's file plugin labels the float stream PortAudio negotiated as 32-bit integer PCM in its WAV
    // header (it only writes integer headers) while the data chunk holds the float samples as played.
    auto probe = probeAudioFile(capture);
    REQUIRE(probe.ok());
    REQUIRE(probe->channels == 2);
    REQUIRE(probe->sampleRate == 48000);
    REQUIRE(probe->encoding == "PCM_32");
    const std::vector<float> played = readDataChunkAsFloat(capture);
    REQUIRE(int64_t(played.size()) == probe->frames * 2);

    // PortAudio primes the device with silence before the first callback: skip it, then every frame
    // must equal the offline render of the same commands.
    size_t lead = 0;
    while (lead < played.size() && played[lead] == 0.0f) ++lead;
    lead -= lead % 2;
    const int64_t frames = int64_t(played.size() - lead) / 2;
    INFO("silence before the first callback: " << lead / 2 << " frames; compared " << frames << " frames");
    REQUIRE(lead / 2 <= 8192);
    REQUIRE(frames >= 24000);
    auto reference = makeToneEngine(dir);
    std::vector<float> expected(size_t(frames) * 2);
    reference->render(expected.data(), int(frames));
    // The tone starts with an exact 0 at frame 0 in the left and right channels: align on frame 1.
    int64_t firstDifference = -1;
    for (int64_t i = 2; i < frames * 2; ++i)
        if (expected[size_t(i)] != played[lead - 2 + size_t(i)]) { firstDifference = i / 2; break; }
    REQUIRE(firstDifference == -1);
    const std::vector<float>& samples = played;
    // And it is the tone: -3 dB, panned a quarter right (equal power).
    const double theta = (0.25 + 1.0) * M_PI / 4.0;
    float peakRight = 0.0f;
    for (size_t i = lead + 1; i < samples.size(); i += 2) peakRight = std::max(peakRight, samples[i]);
    REQUIRE(peakRight == Approx(0.5 * std::pow(10.0, -3.0 / 20.0) * std::sin(theta)).epsilon(1e-4));
}
