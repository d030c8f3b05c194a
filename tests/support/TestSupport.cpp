#include "TestSupport.h"

#include "segue/core/AudioFile.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>

namespace segue::test {

std::string makeTempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    namespace fs = std::filesystem;
    fs::path dir = fs::path(SEGUE_BINARY_DIR) / "test-scratch" /
                   (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

std::string sourcePath(const std::string& relative) {
    return (std::filesystem::path(SEGUE_SOURCE_DIR) / relative).string();
}

void writeWav(const std::string& path, const std::vector<float>& interleaved, int channels, int sampleRate,
              bool pcm16) {
    AudioWriterConfig config{.format = FileFormat::Wav,
                             .sampleFormat = pcm16 ? SampleFormat::Int16 : SampleFormat::Float32,
                             .sampleRate = sampleRate,
                             .channels = channels};
    auto writer = AudioFileWriter::create(path, config);
    if (!writer) {
        std::fprintf(stderr, "writeWav: %s\n", writer.error().describe().c_str());
        std::abort();
    }
    auto written = (*writer)->write(interleaved.data(), int64_t(interleaved.size()) / channels);
    auto closed = (*writer)->close();
    if (!written || !closed) std::abort();
}

std::vector<float> sine(double frequencyHz, int sampleRate, int64_t frames, int channels, double amplitude) {
    std::vector<float> out(size_t(frames) * size_t(channels));
    for (int64_t i = 0; i < frames; ++i) {
        const double v = amplitude * std::sin(2.0 * std::numbers::pi * frequencyHz * double(i) / sampleRate);
        for (int c = 0; c < channels; ++c) out[size_t(i) * size_t(channels) + size_t(c)] = float(v);
    }
    return out;
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream file(path, std::ios::binary);
    file.write(bytes.data(), std::streamsize(bytes.size()));
}

} // namespace segue::test
