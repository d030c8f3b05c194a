// Writer round trips: float bit-exact, 16-bit TPDF dither statistics, 24-bit rounding, FLAC and AIFF,
// exact frame counts for any block size, clipping, and byte-identical output for the same dither seed.

#include "TestSupport.h"

#include "segue/core/AudioFile.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

using namespace segue;

namespace {

std::string readAllBytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

// Writes `samples` with `config`, in blocks of the given sizes (cycled), and returns framesWritten.
int64_t writeFile(const std::string& path, const AudioWriterConfig& config, const std::vector<float>& samples,
                  const std::vector<int64_t>& blockFrames = {}) {
    auto writer = AudioFileWriter::create(path, config);
    REQUIRE(writer.ok());
    const int64_t frames = int64_t(samples.size()) / config.channels;
    int64_t done = 0;
    for (size_t block = 0; done < frames; ++block) {
        const int64_t size = blockFrames.empty() ? frames : blockFrames[block % blockFrames.size()];
        const int64_t count = std::min(size, frames - done);
        REQUIRE((*writer)->write(samples.data() + done * config.channels, count).ok());
        done += count;
    }
    const int64_t written = (*writer)->framesWritten();
    REQUIRE((*writer)->close().ok());
    return written;
}

DecodedAudio decode(const std::string& path) {
    auto decoded = decodeAudioFile(path);
    if (!decoded) FAIL(decoded.error().describe());
    return std::move(decoded).value();
}

struct ErrorStats {
    double maxAbsLsb = 0.0;
    double rmsLsb = 0.0;
    double meanLsb = 0.0;
};

ErrorStats errorInLsb(const std::vector<float>& original, const std::vector<float>& decoded,
                      double lsbPerUnit) {
    REQUIRE(original.size() == decoded.size());
    ErrorStats stats;
    double sum = 0.0, sumSquares = 0.0;
    for (size_t i = 0; i < original.size(); ++i) {
        const double error = (double(decoded[i]) - double(original[i])) * lsbPerUnit;
        stats.maxAbsLsb = std::max(stats.maxAbsLsb, std::fabs(error));
        sum += error;
        sumSquares += error * error;
    }
    stats.meanLsb = sum / double(original.size());
    stats.rmsLsb = std::sqrt(sumSquares / double(original.size()));
    return stats;
}

} // namespace

TEST_CASE("float WAV decodes back bit-exact, values above full scale included", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-float");
    std::vector<float> samples = test::sine(441.0, 44100, 4410, 2, 0.8);
    samples[10] = 1.5f; // float output is not clipped
    samples[11] = -2.25f;
    samples[12] = 1.0e-40f; // a denormal survives
    samples[13] = -0.0f;
    const std::string path = dir + "/float.wav";
    writeFile(path, {.format = FileFormat::Wav, .sampleFormat = SampleFormat::Float32, .sampleRate = 44100},
              samples);

    const DecodedAudio decoded = decode(path);
    CHECK(decoded.info.container == "WAV");
    CHECK(decoded.info.encoding == "FLOAT");
    CHECK(decoded.info.sampleRate == 44100);
    CHECK(decoded.info.channels == 2);
    CHECK(decoded.info.frames == 4410);
    REQUIRE(decoded.samples.size() == samples.size());
    CHECK(std::memcmp(decoded.samples.data(), samples.data(), samples.size() * sizeof(float)) == 0);
}

TEST_CASE("16-bit write: TPDF dither error within 1.5 LSB peak and 0.5 LSB RMS", "[io][writer]") {
    // Expectation: TPDF dither d = u1 - u2 (u uniform on [0,1)) is triangular on (-1, 1) LSB, variance 1/6;
    // rounding adds 1/12, and with TPDF the two add independently of the signal: total error variance
    // 1/4 LSB^2, RMS 0.5 LSB; |error| < |d| + 0.5 < 1.5 LSB. Plain rounding without dither would give an
    // RMS of 0.289 LSB, so the RMS bound also proves the dither is there.
    // Statistical margin: with 96000 samples the RMS estimate has a standard deviation of about 0.001 LSB;
    // the bound 0.5 +- 0.01 LSB is ten of those.
    const std::string dir = test::makeTempDir("io-writer-16");
    const std::vector<float> samples = test::sine(997.0, 48000, 48000, 2, 0.5);
    const std::string path = dir + "/dither.wav";
    writeFile(path, {.format = FileFormat::Wav, .sampleFormat = SampleFormat::Int16, .ditherSeed = 7},
              samples);

    const DecodedAudio decoded = decode(path);
    CHECK(decoded.info.encoding == "PCM_16");
    CHECK(decoded.info.frames == 48000);
    const ErrorStats stats = errorInLsb(samples, decoded.samples, 32768.0);
    CHECK(stats.maxAbsLsb < 1.5);
    CHECK(stats.maxAbsLsb > 1.0); // the triangular tails are reached: dither, not plain rounding
    CHECK(stats.rmsLsb == Approx(0.5).margin(0.01));
    CHECK(std::fabs(stats.meanLsb) < 0.01);
}

TEST_CASE("24-bit round trip is within half an LSB (rounding, no dither)", "[io][writer]") {
    // Rounding to nearest bounds the error by 0.5 LSB (1/16777216). (Its RMS is not the uniform 0.289 LSB:
    // a float above 0.5 has only 24 significant bits, so it sits on a 0.5-LSB grid.)
    const std::string dir = test::makeTempDir("io-writer-24");
    const std::vector<float> samples = test::sine(1234.5, 96000, 20000, 2, 0.9);
    for (const FileFormat format : {FileFormat::Wav, FileFormat::Flac, FileFormat::Aiff, FileFormat::Caf,
                                    FileFormat::W64, FileFormat::Rf64, FileFormat::Au}) {
        const std::string path = dir + "/sine24." + toString(format);
        writeFile(path, {.format = format, .sampleFormat = SampleFormat::Int24, .sampleRate = 96000},
                  samples);
        const DecodedAudio decoded = decode(path);
        INFO(path);
        CHECK(decoded.info.encoding == "PCM_24");
        CHECK(decoded.info.frames == 20000);
        const ErrorStats stats = errorInLsb(samples, decoded.samples, 8388608.0);
        CHECK(stats.maxAbsLsb <= 0.5);
        CHECK(stats.maxAbsLsb > 0.25);          // it was quantised
        CHECK(std::fabs(stats.meanLsb) < 0.01); // round half to even: no DC bias from the ties
    }
}

TEST_CASE("FLAC and AIFF decode to exactly what WAV decodes to", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-containers");
    const std::vector<float> samples = test::sine(440.0, 48000, 9600, 2, 0.7);
    for (const SampleFormat sampleFormat :
         {SampleFormat::Int16, SampleFormat::Int24, SampleFormat::Float32}) {
        const AudioWriterConfig wavConfig{
            .format = FileFormat::Wav, .sampleFormat = sampleFormat, .ditherSeed = 3};
        const std::string wavPath = dir + "/ref-" + toString(sampleFormat) + ".wav";
        writeFile(wavPath, wavConfig, samples);
        const DecodedAudio reference = decode(wavPath);

        for (const FileFormat format : {FileFormat::Flac, FileFormat::Aiff}) {
            if (format == FileFormat::Flac && sampleFormat == SampleFormat::Float32) continue;
            AudioWriterConfig config = wavConfig;
            config.format = format;
            const std::string path = dir + "/copy-" + toString(sampleFormat) + "." + toString(format);
            writeFile(path, config, samples);
            const DecodedAudio decoded = decode(path);
            INFO(path);
            CHECK(decoded.info.container == (format == FileFormat::Flac ? "FLAC" : "AIFF"));
            CHECK(decoded.info.frames == 9600);
            REQUIRE(decoded.samples.size() == reference.samples.size());
            CHECK(std::memcmp(decoded.samples.data(), reference.samples.data(),
                              reference.samples.size() * sizeof(float)) == 0);
        }
    }
}

TEST_CASE("frame counts are exact for any block size, and blocking does not change the bytes",
          "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-blocks");
    const int64_t frames = 12345;
    const std::vector<float> samples = test::sine(300.0, 48000, frames, 2, 0.5);
    for (const FileFormat format : {FileFormat::Wav, FileFormat::Flac, FileFormat::Aiff}) {
        const AudioWriterConfig config{
            .format = format, .sampleFormat = SampleFormat::Int16, .ditherSeed = 11};
        const std::string whole = dir + "/whole." + toString(format);
        const std::string blocked = dir + "/blocked." + toString(format);
        CHECK(writeFile(whole, config, samples) == frames);
        // 1, a prime, and more than the writer's internal 4096-frame chunk.
        CHECK(writeFile(blocked, config, samples, {1, 7, 5000, 13}) == frames);
        auto info = probeAudioFile(blocked);
        REQUIRE(info.ok());
        CHECK(info->frames == frames);
        CHECK(readAllBytes(whole) == readAllBytes(blocked));
    }
}

TEST_CASE("the same dither seed writes identical bytes, another seed does not", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-seed");
    const std::vector<float> samples = test::sine(1000.0, 48000, 4800, 2, 0.25);
    const AudioWriterConfig config{.sampleFormat = SampleFormat::Int16, .ditherSeed = 42};
    AudioWriterConfig otherSeed = config;
    otherSeed.ditherSeed = 43;
    writeFile(dir + "/a.wav", config, samples);
    writeFile(dir + "/b.wav", config, samples);
    writeFile(dir + "/c.wav", otherSeed, samples);
    const std::string a = readAllBytes(dir + "/a.wav");
    CHECK(a.size() == 44 + 4800 * 2 * 2); // canonical 44-byte header, nothing else
    CHECK(a == readAllBytes(dir + "/b.wav"));
    CHECK(a != readAllBytes(dir + "/c.wav"));

    // Float files carry no time-stamped PEAK chunk, so they are reproducible too.
    const AudioWriterConfig floatConfig{.sampleFormat = SampleFormat::Float32};
    writeFile(dir + "/f1.wav", floatConfig, samples);
    writeFile(dir + "/f2.wav", floatConfig, samples);
    CHECK(readAllBytes(dir + "/f1.wav") == readAllBytes(dir + "/f2.wav"));
}

TEST_CASE("integer output clips to full scale and decodes to -1 up to (not including) 1", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-clip");
    const std::vector<float> samples = {1.5f, -1.5f, 4.0f, -4.0f};
    writeFile(dir + "/clip16.wav", {.sampleFormat = SampleFormat::Int16, .channels = 1}, samples);
    writeFile(dir + "/clip24.wav", {.sampleFormat = SampleFormat::Int24, .channels = 1}, samples);
    const DecodedAudio decoded16 = decode(dir + "/clip16.wav");
    const DecodedAudio decoded24 = decode(dir + "/clip24.wav");
    CHECK(decoded16.samples == std::vector<float>{32767.0f / 32768.0f, -1.0f, 32767.0f / 32768.0f, -1.0f});
    CHECK(decoded24.samples ==
          std::vector<float>{8388607.0f / 8388608.0f, -1.0f, 8388607.0f / 8388608.0f, -1.0f});
}

TEST_CASE("writer refuses what it cannot write", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-errors");
    auto flacFloat = AudioFileWriter::create(
        dir + "/x.flac", {.format = FileFormat::Flac, .sampleFormat = SampleFormat::Float32});
    REQUIRE_FALSE(flacFloat.ok());
    CHECK(flacFloat.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(flacFloat.error().message, Catch::Contains("flac 32f") && Catch::Contains("x.flac"));

    auto noChannels = AudioFileWriter::create(dir + "/y.wav", {.channels = 0});
    REQUIRE_FALSE(noChannels.ok());
    CHECK(noChannels.error().code == ErrorCode::InvalidArgument);

    auto noFolder = AudioFileWriter::create(dir + "/missing/z.wav", {});
    REQUIRE_FALSE(noFolder.ok());
    CHECK(noFolder.error().code == ErrorCode::WriteFailed);
    CHECK_THAT(noFolder.error().message, Catch::Contains("missing/z.wav"));

    auto writer = AudioFileWriter::create(dir + "/w.wav", {.channels = 2});
    REQUIRE(writer.ok());
    const std::vector<float> bad = {0.0f, 0.0f, 0.0f, NAN};
    auto refused = (*writer)->write(bad.data(), 2);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(refused.error().message, Catch::Contains("frame 1, channel 1"));
    CHECK((*writer)->framesWritten() == 0);
    REQUIRE((*writer)->close().ok());
    const std::vector<float> good = {0.0f, 0.0f};
    auto afterClose = (*writer)->write(good.data(), 1);
    REQUIRE_FALSE(afterClose.ok());
    CHECK(afterClose.error().code == ErrorCode::WriteFailed);
}

TEST_CASE("lossy formats encode a sine that decodes to the same level and length", "[io][writer]") {
    // Ogg Vorbis, Ogg Opus and MP3 through libsndfile's codecs: a 1 kHz sine at -6 dBFS (RMS -9.03 dBFS)
    // comes back within 0.5 dB, and the decoded length is the written one (MP3 within one frame of 1152).
    const std::string dir = test::makeTempDir("io-writer-lossy");
    const std::vector<float> samples = test::sine(1000.0, 48000, 48000, 2, 0.5);
    for (const FileFormat format : {FileFormat::OggVorbis, FileFormat::OggOpus, FileFormat::Mp3}) {
        const std::string path = dir + "/sine." + toString(format);
        INFO(path);
        writeFile(path, {.format = format, .sampleFormat = SampleFormat::Float32, .sampleRate = 48000},
                  samples);
        const DecodedAudio decoded = decode(path);
        CHECK(decoded.info.channels == 2);
        CHECK(std::llabs(decoded.info.frames - 48000) <= (format == FileFormat::Mp3 ? 1152 : 0));
        const SignalStats stats =
            measureSignal(decoded.samples.data(), decoded.info.frames, 2, decoded.info.sampleRate);
        CHECK(std::fabs(stats.rmsDbfs - (-9.0309)) < 0.5);
        // Bit-identical from run to run (Ogg: the writer fixes libsndfile's random stream serial number).
        const std::string again = dir + "/again." + toString(format);
        writeFile(again, {.format = format, .sampleFormat = SampleFormat::Float32, .sampleRate = 48000},
                  samples);
        CHECK(readAllBytes(path) == readAllBytes(again));
    }
}

TEST_CASE("writer configurations a format cannot store are refused before any file exists", "[io][writer]") {
    auto lossyInt = checkWriterConfig({.format = FileFormat::OggVorbis, .sampleFormat = SampleFormat::Int16});
    REQUIRE_FALSE(lossyInt.ok());
    CHECK_THAT(lossyInt.error().message, Catch::Contains("lossy"));
    auto opusRate = checkWriterConfig(
        {.format = FileFormat::OggOpus, .sampleFormat = SampleFormat::Float32, .sampleRate = 44100});
    REQUIRE_FALSE(opusRate.ok());
    CHECK_THAT(opusRate.error().message, Catch::Contains("44100"));
    auto mp3Channels =
        checkWriterConfig({.format = FileFormat::Mp3, .sampleFormat = SampleFormat::Float32, .channels = 6});
    REQUIRE_FALSE(mp3Channels.ok());
    CHECK(checkWriterConfig({.format = FileFormat::Caf, .sampleFormat = SampleFormat::Float32}).ok());
}

TEST_CASE("a file name's extension names its format, and no other is guessed", "[io][writer]") {
    CHECK(*fileFormatForPath("a/b.WAV") == FileFormat::Wav);
    CHECK(*fileFormatForPath("x.aif") == FileFormat::Aiff);
    CHECK(*fileFormatForPath("x.oga") == FileFormat::OggVorbis);
    CHECK(*fileFormatForPath("x.ogg") == FileFormat::OggVorbis);
    CHECK(*fileFormatForPath("x.opus") == FileFormat::OggOpus);
    CHECK(*fileFormatForPath("x.mp3") == FileFormat::Mp3);
    CHECK(*fileFormatForPath("x.rf64") == FileFormat::Rf64);
    CHECK_THAT(fileFormatForPath("x.voc").error().message, Catch::Contains(".voc"));
    CHECK_THAT(fileFormatForPath("dir.d/out").error().message, Catch::Contains("no extension"));
}

TEST_CASE("format names parse and print", "[io][writer]") {
    CHECK(*parseFileFormat("wav") == FileFormat::Wav);
    CHECK(*parseFileFormat("FLAC") == FileFormat::Flac);
    CHECK(*parseFileFormat("aiff") == FileFormat::Aiff);
    CHECK(*parseSampleFormat("16") == SampleFormat::Int16);
    CHECK(*parseSampleFormat("24") == SampleFormat::Int24);
    CHECK(*parseSampleFormat("32f") == SampleFormat::Float32);
    CHECK(*parseFileFormat("mp3") == FileFormat::Mp3);
    CHECK(*parseFileFormat("vorbis") == FileFormat::OggVorbis);
    CHECK(parseFileFormat("voc").error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(parseSampleFormat("32").error().message, Catch::Contains("'32'"));
    for (const FileFormat format :
         {FileFormat::Wav, FileFormat::Flac, FileFormat::Aiff, FileFormat::Caf, FileFormat::W64,
          FileFormat::Rf64, FileFormat::Au, FileFormat::OggVorbis, FileFormat::OggOpus, FileFormat::Mp3}) {
        CHECK(*parseFileFormat(toString(format)) == format);
        CHECK(*fileFormatForPath(std::string("x.") + toString(format)) == format);
    }
    for (const SampleFormat format : {SampleFormat::Int16, SampleFormat::Int24, SampleFormat::Float32})
        CHECK(*parseSampleFormat(toString(format)) == format);
}
