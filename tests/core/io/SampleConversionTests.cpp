// The writer's float-to-integer conversion: the AVX2 path against the scalar reference, bit for bit, on
// random input (several lengths and seeds, with ties, clipping and signed zeros mixed in); the scalar
// reference against round-half-even computed another way; the chunked dither against one value at a time.

#include "io/SampleConversion.h"
#include "io/TpdfDither.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>
#include <vector>

using namespace segue;

namespace {

// Random samples in about [-1.2, 1.2], one in eight an exact tie at `scale` (k + 0.5 LSB), and the edges.
std::vector<float> randomSamples(int64_t count, uint64_t seed, double scale) {
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> uniform(-1.2, 1.2);
    std::uniform_int_distribution<int> pick(0, 15);
    std::vector<float> samples(static_cast<size_t>(count));
    for (float& s : samples) {
        const int kind = pick(random);
        if (kind == 0) {
            s = float((std::floor(uniform(random) * 1000.0) + 0.5) / scale);
        } else if (kind == 1) {
            const float edges[] = {1.0f,
                                   -1.0f,
                                   0.0f,
                                   -0.0f,
                                   2.5f,
                                   -7.0f,
                                   32767.5f / 32768.0f,
                                   -32768.5f / 32768.0f,
                                   1e-30f,
                                   std::numeric_limits<float>::denorm_min()};
            s = edges[size_t(random() % std::size(edges))];
        } else {
            s = float(uniform(random));
        }
    }
    return samples;
}

std::vector<double> ditherFor(int64_t count, uint64_t seed) {
    io::TpdfDither dither(seed);
    std::vector<double> lsb(static_cast<size_t>(count));
    dither.fill(lsb.data(), count);
    return lsb;
}

const int64_t kLengths[] = {0, 1, 3, 7, 8, 9, 15, 16, 17, 63, 1000, 4096, 8195};
const uint64_t kSeeds[] = {0, 1, 2, 12345, 0xFFFFFFFFFFFFFFFFull};

} // namespace

TEST_CASE("16-bit conversion: the AVX2 path is bit-identical to the scalar reference", "[io][conversion]") {
    if (io::activeConversionPath() != io::ConversionPath::Avx2) {
        WARN("this CPU has no AVX2: only the scalar path runs here");
        return;
    }
    int64_t compared = 0;
    for (uint64_t seed : kSeeds) {
        for (int64_t length : kLengths) {
            const std::vector<float> in = randomSamples(length, seed, 32768.0);
            const std::vector<double> dither = ditherFor(length, seed);
            std::vector<int16_t> scalar(size_t(length) + 1, 0x5555), avx2(size_t(length) + 1, 0x5555);
            io::convertToInt16(io::ConversionPath::Scalar, in.data(), dither.data(), scalar.data(), length);
            io::convertToInt16(io::ConversionPath::Avx2, in.data(), dither.data(), avx2.data(), length);
            INFO("seed " << seed << ", " << length << " samples");
            REQUIRE(std::memcmp(scalar.data(), avx2.data(), scalar.size() * sizeof(int16_t)) == 0);
            CHECK(avx2[size_t(length)] == 0x5555); // nothing written past the end
            compared += length;
        }
    }
    CHECK(compared == 5 * 13430);
}

TEST_CASE("24-bit conversion: the AVX2 path is bit-identical to the scalar reference", "[io][conversion]") {
    if (io::activeConversionPath() != io::ConversionPath::Avx2) {
        WARN("this CPU has no AVX2: only the scalar path runs here");
        return;
    }
    for (uint64_t seed : kSeeds) {
        for (int64_t length : kLengths) {
            const std::vector<float> in = randomSamples(length, seed, 8388608.0);
            std::vector<int32_t> scalar(size_t(length) + 1, 0x55), avx2(size_t(length) + 1, 0x55);
            io::convertToInt24(io::ConversionPath::Scalar, in.data(), scalar.data(), length);
            io::convertToInt24(io::ConversionPath::Avx2, in.data(), avx2.data(), length);
            INFO("seed " << seed << ", " << length << " samples");
            REQUIRE(std::memcmp(scalar.data(), avx2.data(), scalar.size() * sizeof(int32_t)) == 0);
        }
    }
}

TEST_CASE("the scalar reference rounds half to even and clips", "[io][conversion]") {
    const std::vector<float> in = randomSamples(20000, 3, 32768.0);
    const std::vector<double> dither = ditherFor(20000, 3);
    std::vector<int16_t> out16(in.size());
    std::vector<int32_t> out24(in.size());
    io::convertToInt16(io::ConversionPath::Scalar, in.data(), dither.data(), out16.data(),
                       int64_t(in.size()));
    io::convertToInt24(io::ConversionPath::Scalar, in.data(), out24.data(), int64_t(in.size()));
    REQUIRE(std::fegetround() == FE_TONEAREST); // nearbyint rounds half to even in this mode
    int ties = 0;
    for (size_t i = 0; i < in.size(); ++i) {
        const double x16 = double(in[i]) * 32768.0 + dither[i];
        CHECK(out16[i] == int16_t(std::clamp(std::nearbyint(x16), -32768.0, 32767.0)));
        const double x24 = double(in[i]) * 8388608.0;
        CHECK(out24[i] == int32_t(std::clamp(std::nearbyint(x24), -8388608.0, 8388607.0)) * 256);
        ties += x24 - std::floor(x24) == 0.5;
    }
    CHECK(ties > 100); // the input exercised the tie rule
    // Exact ties: 0.5 -> 0, 1.5 -> 2, -0.5 -> 0, -1.5 -> -2 LSB.
    const float halves[] = {0.5f / 8388608.0f, 1.5f / 8388608.0f, -0.5f / 8388608.0f, -1.5f / 8388608.0f};
    int32_t rounded[4];
    io::convertToInt24(halves, rounded, 4);
    CHECK(rounded[0] == 0);
    CHECK(rounded[1] == 2 * 256);
    CHECK(rounded[2] == 0);
    CHECK(rounded[3] == -2 * 256);
}

TEST_CASE("the chunked dither draws the same values as one at a time", "[io][conversion]") {
    for (uint64_t seed : kSeeds) {
        io::TpdfDither one(seed), chunked(seed);
        std::vector<double> values(1000);
        chunked.fill(values.data(), 7);
        chunked.fill(values.data() + 7, 993);
        for (size_t i = 0; i < values.size(); ++i)
            REQUIRE(values[i] == one.nextLsb());
        CHECK(chunked.nextLsb() == one.nextLsb());
    }
}

TEST_CASE("firstNonFinite finds the first NaN or infinity", "[io][conversion]") {
    std::vector<float> samples(1000, 0.25f);
    CHECK(io::firstNonFinite(samples.data(), 1000) == -1);
    CHECK(io::firstNonFinite(samples.data(), 0) == -1);
    samples[700] = std::numeric_limits<float>::infinity();
    CHECK(io::firstNonFinite(samples.data(), 1000) == 700);
    CHECK(io::firstNonFinite(samples.data(), 700) == -1);
    samples[257] = -std::numeric_limits<float>::quiet_NaN();
    CHECK(io::firstNonFinite(samples.data(), 1000) == 257);
    samples[0] = -std::numeric_limits<float>::infinity();
    CHECK(io::firstNonFinite(samples.data(), 1000) == 0);
    samples[0] = std::numeric_limits<float>::max();
    CHECK(io::firstNonFinite(samples.data(), 1000) == 257);
}
