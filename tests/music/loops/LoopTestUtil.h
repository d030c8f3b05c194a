#pragma once
// Helpers of the [loops] tests: hand-made WAV/AIFF files with loop chunks, synthetic loops, seam scores.

#include "segue/music/loops/LoopMetadata.h"
#include "segue/music/loops/LoopStretch.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace segue::test::loops {

inline void putLe(std::string& s, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i)
        s.push_back(char(uint8_t(v >> (8 * i))));
}
inline void putBe(std::string& s, uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i)
        s.push_back(char(uint8_t(v >> (8 * i))));
}
inline uint32_t floatBits(float f) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    return bits;
}

// A 24-byte acid chunk body.
inline std::string acidBody(uint32_t flags, uint16_t root, uint32_t beats, uint16_t den, uint16_t num, float bpm) {
    std::string b;
    putLe(b, flags, 4);
    putLe(b, root, 2);
    putLe(b, 0x8000, 2);
    putLe(b, 0, 4);
    putLe(b, beats, 4);
    putLe(b, den, 2);
    putLe(b, num, 2);
    putLe(b, floatBits(bpm), 4);
    return b;
}

// A 16-bit mono WAV of `frames` frames of a quiet ramp, with an optional extra chunk before the data.
inline std::string wavBytes(int sampleRate, int64_t frames, const std::string& chunkId = "",
                            const std::string& chunkBody = "") {
    std::string fmt;
    putLe(fmt, 1, 2);
    putLe(fmt, 1, 2);
    putLe(fmt, uint32_t(sampleRate), 4);
    putLe(fmt, uint32_t(sampleRate * 2), 4);
    putLe(fmt, 2, 2);
    putLe(fmt, 16, 2);
    std::string data;
    for (int64_t i = 0; i < frames; ++i)
        putLe(data, uint16_t(int16_t((i % 200) * 50 - 5000)), 2);
    std::string body = "WAVE";
    body += "fmt ";
    putLe(body, fmt.size(), 4);
    body += fmt;
    if (!chunkId.empty()) {
        body += chunkId;
        putLe(body, chunkBody.size(), 4);
        body += chunkBody;
        if (chunkBody.size() % 2) body.push_back('\0');
    }
    body += "data";
    putLe(body, data.size(), 4);
    body += data;
    std::string file = "RIFF";
    putLe(file, body.size(), 4);
    return file + body;
}

// An 8-bit-extended AIFF (16-bit mono) with a basc chunk (Apple Loops).
inline std::string aiffWithBasc(int sampleRate, int64_t frames, uint32_t beats, uint16_t root, uint16_t num,
                                uint16_t den, uint16_t loopType) {
    std::string comm;
    putBe(comm, 1, 2);
    putBe(comm, uint32_t(frames), 4);
    putBe(comm, 16, 2);
    // 80-bit extended sample rate
    int exponent = 16383 + 31;
    uint64_t mantissa = uint64_t(uint32_t(sampleRate));
    while (!(mantissa & 0x80000000ull)) {
        mantissa <<= 1;
        --exponent;
    }
    putBe(comm, uint32_t(exponent), 2);
    putBe(comm, mantissa << 32, 8);
    std::string basc;
    putBe(basc, 1, 4);
    putBe(basc, beats, 4);
    putBe(basc, root, 2);
    putBe(basc, 2, 2); // major
    putBe(basc, num, 2);
    putBe(basc, den, 2);
    putBe(basc, loopType, 2);
    basc.resize(84, '\0');
    std::string ssnd;
    putBe(ssnd, 0, 4);
    putBe(ssnd, 0, 4);
    for (int64_t i = 0; i < frames; ++i)
        putBe(ssnd, uint16_t(int16_t((i % 100) * 10)), 2);
    std::string body = "AIFF";
    body += "COMM";
    putBe(body, comm.size(), 4);
    body += comm;
    body += "basc";
    putBe(body, basc.size(), 4);
    body += basc;
    body += "SSND";
    putBe(body, ssnd.size(), 4);
    body += ssnd;
    std::string file = "FORM";
    putBe(file, body.size(), 4);
    return file + body;
}

// A loop-able tone: partials with whole cycles in `frames`, an amplitude LFO of whole periods.
inline std::vector<float> tonalLoop(int sampleRate, int64_t frames, double baseCycles = 441.0 * 2) {
    std::vector<float> x(static_cast<size_t>(frames));
    const double partials[][2] = {{1.0, 0.5}, {2.0, 0.2}, {3.0, 0.12}, {5.0, 0.05}};
    for (int64_t n = 0; n < frames; ++n) {
        const double p = double(n) / double(frames);
        double v = 0.0;
        for (const auto& partial : partials)
            v += partial[1] * std::sin(2.0 * M_PI * std::fmod(baseCycles * partial[0] * p, 1.0));
        x[size_t(n)] = float(v * (0.8 + 0.2 * std::sin(2.0 * M_PI * 2.0 * p)));
    }
    (void)sampleRate;
    return x;
}

inline music::LoopMetadata loopMetadata(int sampleRate, int64_t frames, int beats, std::optional<int> root,
                                        int channels = 1) {
    music::LoopMetadata m;
    m.path = "<test loop>";
    m.sampleRate = sampleRate;
    m.channels = channels;
    m.fileFrames = frames;
    m.chunk = music::LoopChunk::Acid;
    m.kind = music::LoopKind::Loop;
    m.beats = beats;
    m.rootNote = root;
    m.loopStartFrame = 0;
    m.loopEndFrame = frames;
    m.bpm = music::deriveLoopBpm(beats, 4, sampleRate, frames);
    return m;
}

// Click score of a loop's seam (first channel): the largest |second difference| within +-4 frames of the
// wrap, over the 99.9th percentile of |second difference| over the whole (wrapped) loop.
inline double seamClickScore(const std::vector<float>& x, int channels = 1) {
    const int64_t frames = int64_t(x.size()) / channels;
    auto at = [&](int64_t i) { return double(x[size_t(((i % frames + frames) % frames) * channels)]); };
    std::vector<double> d2(static_cast<size_t>(frames));
    for (int64_t i = 0; i < frames; ++i)
        d2[size_t(i)] = std::abs(at(i + 1) - 2.0 * at(i) + at(i - 1));
    double seam = 0.0;
    for (int64_t i = -4; i <= 4; ++i)
        seam = std::max(seam, d2[size_t((i + frames) % frames)]);
    std::vector<double> sorted = d2;
    const size_t k = size_t(0.999 * double(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
    return sorted[k] > 0.0 ? seam / sorted[k] : 0.0;
}

} // namespace segue::test::loops
