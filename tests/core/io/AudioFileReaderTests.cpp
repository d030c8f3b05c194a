// Reader: hostile files are refused with the right code and a message naming the file; good files decode
// with exact frame counts; the streaming reader delivers the same samples for any block size.

#include "TestSupport.h"

#include "segue/core/AudioFile.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

using namespace segue;

namespace {

std::string readAllBytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

void writeWith(const std::string& path, const std::vector<float>& samples, const AudioWriterConfig& config) {
    auto writer = AudioFileWriter::create(path, config);
    REQUIRE(writer.ok());
    REQUIRE((*writer)->write(samples.data(), int64_t(samples.size()) / config.channels).ok());
    REQUIRE((*writer)->close().ok());
}

// Drops the last `bytes` bytes of a file.
void chop(const std::string& path, size_t bytes) {
    const std::string content = readAllBytes(path);
    REQUIRE(content.size() > bytes);
    test::writeBytes(path, content.substr(0, content.size() - bytes));
}

} // namespace

TEST_CASE("probe reports container, encoding, rate, channels and frames", "[io][reader]") {
    const std::string dir = test::makeTempDir("io-reader-probe");
    const std::string path = dir + "/probe.wav";
    test::writeWav(path, test::sine(440.0, 44100, 22050, 2), 2, 44100, true);
    auto info = probeAudioFile(path);
    REQUIRE(info.ok());
    CHECK(info->path == path);
    CHECK(info->container == "WAV");
    CHECK(info->encoding == "PCM_16");
    CHECK(info->sampleRate == 44100);
    CHECK(info->channels == 2);
    CHECK(info->frames == 22050);
    CHECK(info->durationSeconds() == Approx(0.5).epsilon(1e-12));
}

TEST_CASE("a truncated body is CorruptFile naming the path and both frame counts", "[io][reader]") {
    const std::string dir = test::makeTempDir("io-reader-truncated");
    const std::vector<float> samples = test::sine(440.0, 48000, 1000, 2);

    SECTION("float WAV, 400 bytes short: 50 frames missing") {
        const std::string path = dir + "/cut-float.wav";
        test::writeWav(path, samples, 2, 48000); // 8 bytes per frame
        chop(path, 400);
        for (const auto& error : {probeAudioFile(path).error(), decodeAudioFile(path).error()}) {
            CHECK(error.code == ErrorCode::CorruptFile);
            CHECK_THAT(error.message, Catch::Contains(path) && Catch::Contains("truncated") &&
                                          Catch::Contains("declares 1000 frames") &&
                                          Catch::Contains("holds 950") &&
                                          Catch::Contains("50 frames missing"));
        }
        auto reader = AudioFileReader::open(path);
        CHECK(reader.error().code == ErrorCode::CorruptFile);
    }
    SECTION("16-bit WAV, 3 bytes short: the partial frame counts as missing") {
        const std::string path = dir + "/cut-16.wav";
        test::writeWav(path, samples, 2, 48000, true); // 4 bytes per frame
        chop(path, 3);
        auto decoded = decodeAudioFile(path);
        REQUIRE_FALSE(decoded.ok());
        CHECK(decoded.error().code == ErrorCode::CorruptFile);
        CHECK_THAT(decoded.error().message,
                   Catch::Contains(path) && Catch::Contains("1000") && Catch::Contains("holds 999"));
    }
    SECTION("24-bit AIFF") {
        const std::string path = dir + "/cut.aiff";
        writeWith(path, samples, {.format = FileFormat::Aiff, .sampleFormat = SampleFormat::Int24});
        chop(path, 6 * 100); // 6 bytes per frame
        auto decoded = decodeAudioFile(path);
        REQUIRE_FALSE(decoded.ok());
        CHECK(decoded.error().code == ErrorCode::CorruptFile);
        CHECK_THAT(decoded.error().message,
                   Catch::Contains(path) && Catch::Contains("1000") && Catch::Contains("holds 900"));
    }
    SECTION("FLAC: the header is intact, decoding finds the body short") {
        const std::string path = dir + "/cut.flac";
        const std::vector<float> noise = test::sine(3001.0, 48000, 48000, 2, 0.9);
        writeWith(path, noise, {.format = FileFormat::Flac, .sampleFormat = SampleFormat::Int16});
        chop(path, readAllBytes(path).size() / 2);
        auto decoded = decodeAudioFile(path);
        REQUIRE_FALSE(decoded.ok());
        CHECK(decoded.error().code == ErrorCode::CorruptFile);
        CHECK_THAT(decoded.error().message, Catch::Contains(path) && Catch::Contains("48000 frames"));
    }
}

TEST_CASE("not audio, missing, a directory: the right code, the path in the message", "[io][reader]") {
    const std::string dir = test::makeTempDir("io-reader-bad");

    const std::string noise = dir + "/x.wav";
    std::string bytes(4096, '\0');
    uint32_t state = 12345u;
    for (char& byte : bytes) {
        state = state * 1664525u + 1013904223u; // fixed LCG: the same "random" bytes every run
        byte = char(state >> 24);
    }
    test::writeBytes(noise, bytes);
    auto notAudio = decodeAudioFile(noise);
    REQUIRE_FALSE(notAudio.ok());
    CHECK(notAudio.error().code == ErrorCode::UnsupportedFormat);
    CHECK_THAT(notAudio.error().message,
               Catch::Contains(noise) && Catch::Contains("libsndfile") && Catch::Contains("not recognised"));

    auto missing = decodeAudioFile(dir + "/nope.wav");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().code == ErrorCode::FileNotFound);
    CHECK_THAT(missing.error().message, Catch::Contains(dir + "/nope.wav"));

    auto folder = probeAudioFile(dir);
    REQUIRE_FALSE(folder.ok());
    CHECK(folder.error().code == ErrorCode::FileUnreadable);
    CHECK_THAT(folder.error().message, Catch::Contains(dir));

    const std::string empty = dir + "/empty.wav";
    test::writeBytes(empty, "");
    auto emptyFile = probeAudioFile(empty);
    REQUIRE_FALSE(emptyFile.ok());
    CHECK_THAT(emptyFile.error().message, Catch::Contains(empty));
}

TEST_CASE("limits are checked before decoding", "[io][reader]") {
    const std::string dir = test::makeTempDir("io-reader-limits");

    const std::string threeChannels = dir + "/three.wav";
    test::writeWav(threeChannels, test::sine(440.0, 48000, 480, 3), 3, 48000);
    auto refused = decodeAudioFile(threeChannels, {.maxChannels = 2});
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().code == ErrorCode::LimitExceeded);
    CHECK_THAT(refused.error().message, Catch::Contains(threeChannels) && Catch::Contains("3 channels") &&
                                            Catch::Contains("at most 2"));
    auto accepted = decodeAudioFile(threeChannels, {.maxChannels = 3});
    REQUIRE(accepted.ok());
    CHECK(accepted->info.channels == 3);
    CHECK(accepted->samples.size() == 3u * 480u);

    const std::string slow = dir + "/rate4000.wav";
    test::writeWav(slow, test::sine(440.0, 4000, 400, 1), 1, 4000);
    auto tooSlow = probeAudioFile(slow);
    REQUIRE_FALSE(tooSlow.ok());
    CHECK(tooSlow.error().code == ErrorCode::LimitExceeded);
    CHECK_THAT(tooSlow.error().message,
               Catch::Contains(slow) && Catch::Contains("4000 Hz") && Catch::Contains("8000..192000"));

    const std::string fast = dir + "/rate384k.wav";
    test::writeWav(fast, test::sine(440.0, 384000, 400, 1), 1, 384000);
    CHECK(probeAudioFile(fast).error().code == ErrorCode::LimitExceeded);

    const std::string longer = dir + "/long.wav";
    test::writeWav(longer, test::sine(440.0, 48000, 101, 1), 1, 48000);
    CHECK(probeAudioFile(longer, {.maxFrames = 101}).ok());
    auto tooLong = probeAudioFile(longer, {.maxFrames = 100});
    REQUIRE_FALSE(tooLong.ok());
    CHECK(tooLong.error().code == ErrorCode::LimitExceeded);
    CHECK_THAT(tooLong.error().message, Catch::Contains("101 frames"));

    auto tooBig = probeAudioFile(longer, {.maxFileBytes = 100});
    REQUIRE_FALSE(tooBig.ok());
    CHECK(tooBig.error().code == ErrorCode::LimitExceeded);
    CHECK_THAT(tooBig.error().message, Catch::Contains(longer) && Catch::Contains("bytes"));
}

TEST_CASE("a NaN in a float file is CorruptFile naming frame and channel", "[io][reader]") {
    const std::string dir = test::makeTempDir("io-reader-nan");
    const std::string path = dir + "/nan.wav";
    std::vector<float> samples(2 * 300, 0.0f);
    samples[2 * 123 + 1] = 0.25f; // frame 123, channel 1: a marker to patch into a NaN
    test::writeWav(path, samples, 2, 48000);

    std::string bytes = readAllBytes(path);
    const float marker = 0.25f;
    const float nan = NAN;
    const size_t at =
        bytes.find(std::string(reinterpret_cast<const char*>(&marker), 4)); // little-endian host
    REQUIRE(at != std::string::npos);
    std::memcpy(bytes.data() + at, &nan, 4);
    test::writeBytes(path, bytes);

    CHECK(probeAudioFile(path).ok()); // the header is fine
    auto decoded = decodeAudioFile(path);
    REQUIRE_FALSE(decoded.ok());
    CHECK(decoded.error().code == ErrorCode::CorruptFile);
    CHECK_THAT(decoded.error().message,
               Catch::Contains(path) && Catch::Contains("NaN") && Catch::Contains("frame 123, channel 1"));
}

TEST_CASE("streaming reader matches decode for any block size and seeks exactly", "[io][reader]") {
    const std::string dir = test::makeTempDir("io-reader-stream");
    const std::string path = dir + "/stream.flac";
    const int64_t frames = 10007;
    writeWith(path, test::sine(523.25, 48000, frames, 2, 0.6),
              {.format = FileFormat::Flac, .sampleFormat = SampleFormat::Int24});
    auto whole = decodeAudioFile(path);
    REQUIRE(whole.ok());
    REQUIRE(whole->info.frames == frames);

    for (const int64_t blockFrames : {int64_t{1}, int64_t{7}, int64_t{4099}, int64_t{20000}}) {
        auto reader = AudioFileReader::open(path);
        REQUIRE(reader.ok());
        std::vector<float> streamed;
        std::vector<float> block(size_t(blockFrames) * 2);
        for (;;) {
            auto got = (*reader)->read(block.data(), blockFrames);
            REQUIRE(got.ok());
            if (*got == 0) break;
            streamed.insert(streamed.end(), block.begin(), block.begin() + *got * 2);
        }
        INFO("block of " << blockFrames << " frames");
        CHECK(int64_t(streamed.size()) == frames * 2);
        CHECK(streamed == whole->samples);
    }

    auto reader = AudioFileReader::open(path);
    REQUIRE(reader.ok());
    REQUIRE((*reader)->seek(5000).ok());
    std::vector<float> block(2 * 10);
    auto got = (*reader)->read(block.data(), 10);
    REQUIRE(got.ok());
    CHECK(*got == 10);
    CHECK(std::equal(block.begin(), block.end(), whole->samples.begin() + 2 * 5000));

    REQUIRE((*reader)->seek(frames - 3).ok());
    got = (*reader)->read(block.data(), 10);
    REQUIRE(got.ok());
    CHECK(*got == 3);
    got = (*reader)->read(block.data(), 10);
    REQUIRE(got.ok());
    CHECK(*got == 0);

    CHECK((*reader)->seek(-1).error().code == ErrorCode::InvalidArgument);
    CHECK((*reader)->seek(frames + 1).error().code == ErrorCode::InvalidArgument);
}
