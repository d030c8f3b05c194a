// Fuzz target: the audio-file loader (header checks, libsndfile decoding, truncation and NaN checks).
// Each input is written to a file in a RAM-backed folder and decoded through the same path the loader
// thread uses.
#include "segue/core/AudioFile.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = [] {
        const char* shm = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        return std::string(shm) + "/segue-fuzz-audio-" + std::to_string(::getpid()) + ".wav";
    }();
    if (FILE* file = std::fopen(path.c_str(), "wb")) {
        std::fwrite(data, 1, size, file);
        std::fclose(file);
    }
    segue::AudioLimits limits;
    limits.maxFrames = 1 << 20; // keep each input cheap
    auto decoded = segue::decodeAudioFile(path, limits);
    if (decoded) {
        const auto& info = decoded->info;
        if (decoded->samples.size() != size_t(info.frames) * size_t(info.channels)) __builtin_trap();
        for (float x : decoded->samples)
            if (!(x == x)) __builtin_trap(); // the loader rejects NaN
    }
    return 0;
}
