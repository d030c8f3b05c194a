// Accuracy and exactness of the resampling kernels (segue/core/Interpolation.h).
//
// Numbers asserted (measured on the development machine in brackets; bounds sit just below):
//   SINAD, 44.1 -> 48 kHz, fitted amplitude/phase:  linear 62.4 / 34.0 / 20.4 dB at 1 / 5 / 10 kHz,
//   cubic 110.7 / 54.8 / 30.6, sinc 109.1 / 109.7 / 105.3 (95.8 at 17.64 kHz = 0.8 Nyquist).
//   Strict SINAD (against the exact ideal, gain error counted): linear 54.7, cubic 103.2, sinc 102.5 at 1
//   kHz. Alias rejection, 15 kHz pitched up 2x into 48 kHz: sinc 100.9 dB (44.1 kHz source), 109.0 (48 kHz);
//   linear 3.4 / cubic 2.0: polynomial kernels reject (almost) nothing.
//   Pitch error of a resampled 1 kHz sine over 10 s: below 4e-7 cent for every tier and ratio.

#include "dsp/SignalAnalysis.h"
#include "dsp/SimdPath.h"
#include "dsp/SincTable.h"
#include "segue/core/Interpolation.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace segue;

namespace {

constexpr InterpolationTier kTiers[] = {InterpolationTier::Linear, InterpolationTier::Cubic,
                                        InterpolationTier::Sinc};

std::vector<float> noise(size_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
    std::vector<float> v(count);
    for (float& x : v)
        x = dist(rng);
    return v;
}

bool bitEqual(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Exact closed form of the position after `frames` output frames.
SourcePosition advanced(SourcePosition start, uint64_t step, uint64_t frames) {
    // frames * step can exceed 64 bits: split the step into its integer and fractional parts.
    __extension__ typedef unsigned __int128 U128;
    const U128 total = U128(frames) * step + start.frac;
    return {start.frame + int64_t(uint64_t(total >> 32)), uint32_t(uint64_t(total))};
}

} // namespace

TEST_CASE("interpolation tier names round-trip", "[dsp]") {
    for (InterpolationTier tier : kTiers) {
        InterpolationTier parsed = InterpolationTier::Linear;
        REQUIRE(parseInterpolationTier(toString(tier), parsed));
        CHECK(parsed == tier);
    }
    InterpolationTier unchanged = InterpolationTier::Cubic;
    CHECK_FALSE(parseInterpolationTier("Sinc", unchanged));
    CHECK_FALSE(parseInterpolationTier("", unchanged));
    CHECK_FALSE(parseInterpolationTier(nullptr, unchanged));
    CHECK(unchanged == InterpolationTier::Cubic);
    CHECK(std::string(toString(InterpolationTier::Sinc)) == "sinc");
}

TEST_CASE("stepFromRatio rounds to the nearest 2^-32", "[dsp]") {
    CHECK(stepFromRatio(1.0) == kFixedOne);
    CHECK(stepFromRatio(0.5) == kFixedOne / 2);
    CHECK(stepFromRatio(16.0) == kMaxStep);
    const double unit = 1.0 / double(kFixedOne);
    CHECK(stepFromRatio(1.0 + 0.49 * unit) == kFixedOne);
    CHECK(stepFromRatio(1.0 + 0.51 * unit) == kFixedOne + 1);
    CHECK(stepFromRatio(1.0 - 0.51 * unit) == kFixedOne - 1);
    CHECK(stepFromRatio(0.0) == 0);
    CHECK(stepFromRatio(-2.0) == 0);
    CHECK(stepFromRatio(std::numeric_limits<double>::quiet_NaN()) == 0);
    for (double ratio : {44100.0 / 48000.0, 0.5 * 44100.0 / 48000.0, 1.7, 3.14159, 15.99}) {
        const uint64_t step = stepFromRatio(ratio);
        CHECK(std::abs(ratioFromStep(step) - ratio) <= 0.5 * unit);
        CHECK(stepFromRatio(ratioFromStep(step)) == step);
    }
}

TEST_CASE("kernelExtent is exactly the frames each tier reads", "[dsp]") {
    CHECK(kernelExtent(InterpolationTier::Linear, kFixedOne).before == 0);
    CHECK(kernelExtent(InterpolationTier::Linear, kFixedOne).after == 1);
    CHECK(kernelExtent(InterpolationTier::Cubic, kMaxStep).before == 1);
    CHECK(kernelExtent(InterpolationTier::Cubic, kMaxStep).after == 2);
    CHECK(kernelExtent(InterpolationTier::Sinc, kFixedOne / 3).before == 15);
    CHECK(kernelExtent(InterpolationTier::Sinc, kFixedOne).after == 16);
    CHECK(kernelExtent(InterpolationTier::Sinc, kMaxStep).after == kMaxKernelExtent);

    // Grows with the step, never beyond the bound.
    int previous = 0;
    for (uint64_t step = kFixedOne / 4; step <= kMaxStep; step += kFixedOne / 64) {
        const KernelExtent e = kernelExtent(InterpolationTier::Sinc, step);
        REQUIRE(e.after >= previous);
        REQUIRE(e.after <= kMaxKernelExtent);
        REQUIRE(e.before == e.after - 1);
        previous = e.after;
    }
    CHECK(kernelExtent(InterpolationTier::Sinc, 2 * kFixedOne).after >= 32); // 16 zero crossings * 2

    // A NaN at the first or last frame read poisons the output; one frame further out does not.
    for (InterpolationTier tier : kTiers) {
        for (int channels : {1, 2}) {
            for (double ratio : {0.3, 1.0, 1.0001, 1.5, 2.0, 7.3, 10.0, 16.0}) {
                const uint64_t step = std::min(stepFromRatio(ratio), kMaxStep);
                const KernelExtent e = kernelExtent(tier, step);
                const int64_t centre = 200;
                for (int64_t offset :
                     {-int64_t(e.before) - 1, -int64_t(e.before), int64_t(e.after), int64_t(e.after) + 1}) {
                    std::vector<float> src(400 * size_t(channels), 0.25f);
                    for (int c = 0; c < channels; ++c)
                        src[size_t((centre + offset) * channels + c)] =
                            std::numeric_limits<float>::quiet_NaN();
                    SourcePosition pos{centre, 0x80000000u};
                    float left = 0.0f, right = 0.0f;
                    resample(tier, src.data(), channels, pos, step, &left, &right, 1);
                    const bool inside = offset >= -e.before && offset <= e.after;
                    INFO(toString(tier)
                         << " channels " << channels << " ratio " << ratio << " offset " << offset);
                    CHECK(std::isnan(left) == inside);
                    if (channels == 2) CHECK(std::isnan(right) == inside);
                }
            }
        }
    }
}

TEST_CASE("every tier passes samples through bit-exact at ratio 1", "[dsp]") {
    for (InterpolationTier tier : kTiers) {
        for (int channels : {1, 2}) {
            const int frames = 1000;
            const int64_t guard = kMaxKernelExtent;
            std::vector<float> src = noise(size_t((frames + 2 * guard) * channels), 7);
            std::vector<float> left(frames), right(frames);
            SourcePosition pos{guard, 0};
            // Uneven blocks, including 1 and primes.
            int done = 0;
            for (int block : {1, 7, 64, 127, 301, 500}) {
                block = std::min(block, frames - done);
                resample(tier, src.data(), channels, pos, kFixedOne, left.data() + done, right.data() + done,
                         block);
                done += block;
            }
            REQUIRE(done == frames);
            CHECK(pos.frame == guard + frames);
            CHECK(pos.frac == 0);
            int mismatches = 0;
            for (int n = 0; n < frames; ++n) {
                if (std::memcmp(&left[size_t(n)], &src[size_t((guard + n) * channels)], sizeof(float)) != 0)
                    ++mismatches;
                if (channels == 2 &&
                    std::memcmp(&right[size_t(n)], &src[size_t((guard + n) * 2 + 1)], sizeof(float)) != 0)
                    ++mismatches;
            }
            INFO(toString(tier) << " channels " << channels);
            CHECK(mismatches == 0);
        }
    }
}

TEST_CASE("output does not depend on how a render is split into calls", "[dsp]") {
    std::mt19937 rng(42);
    for (InterpolationTier tier : kTiers) {
        for (int channels : {1, 2}) {
            for (double ratio : {0.37, 44100.0 / 48000.0, 1.0, 1.2345, 2.0, 5.5}) {
                const uint64_t step = stepFromRatio(ratio);
                const int frames = 3001;
                const int64_t guard = kMaxKernelExtent + 2;
                const int64_t srcFrames = int64_t(frames * ratio) + 2 * guard + 8;
                const std::vector<float> src = noise(size_t(srcFrames * channels), 11);
                const SourcePosition start{guard, ratio == 1.0 ? 0x12345678u : 0xDEADBEEFu};

                std::vector<float> wholeL(frames), wholeR(frames);
                SourcePosition whole = start;
                resample(tier, src.data(), channels, whole, step, wholeL.data(), wholeR.data(), frames);

                std::vector<float> partL(frames), partR(frames);
                SourcePosition part = start;
                std::uniform_int_distribution<int> blockDist(0, 700);
                for (int done = 0; done < frames;) {
                    const int block = std::min(blockDist(rng), frames - done);
                    resample(tier, src.data(), channels, part, step, partL.data() + done, partR.data() + done,
                             block);
                    done += block;
                }
                INFO(toString(tier) << " channels " << channels << " ratio " << ratio);
                CHECK(bitEqual(wholeL, partL));
                if (channels == 2) CHECK(bitEqual(wholeR, partR));
                CHECK(whole.frame == part.frame);
                CHECK(whole.frac == part.frac);
                const SourcePosition expected = advanced(start, step, frames);
                CHECK(whole.frame == expected.frame);
                CHECK(whole.frac == expected.frac);
            }
        }
    }
}

TEST_CASE("stereo channels match the mono kernel", "[dsp]") {
    const uint64_t step = stepFromRatio(1.37);
    const int frames = 777;
    const int64_t guard = kMaxKernelExtent;
    const int64_t srcFrames = int64_t(frames * 1.37) + 2 * guard + 8;
    const std::vector<float> mono = noise(size_t(srcFrames), 3);
    std::vector<float> stereo(size_t(srcFrames) * 2);
    for (size_t i = 0; i < mono.size(); ++i)
        stereo[2 * i] = stereo[2 * i + 1] = mono[i];
    for (InterpolationTier tier : kTiers) {
        std::vector<float> m(frames), l(frames), r(frames);
        SourcePosition a{guard, 0x1000u}, b{guard, 0x1000u};
        resample(tier, mono.data(), 1, a, step, m.data(), nullptr, frames);
        resample(tier, stereo.data(), 2, b, step, l.data(), r.data(), frames);
        INFO(toString(tier));
        CHECK(bitEqual(l, r));
        double worst = 0.0;
        for (int n = 0; n < frames; ++n)
            worst = std::max(worst, double(std::abs(m[size_t(n)] - l[size_t(n)])));
        // Linear and cubic perform the same operations per channel; sinc sums in another order.
        if (tier == InterpolationTier::Sinc) {
            CHECK(worst < 1e-6);
        } else {
            CHECK(worst == 0.0);
        }
    }
}

TEST_CASE("position after 10^9 frames equals N * step exactly", "[dsp]") {
    std::mt19937 rng(2024);
    const struct {
        InterpolationTier tier;
        uint64_t frames;
    } runs[] = {{InterpolationTier::Linear, 1000000000},
                {InterpolationTier::Cubic, 20000000},
                {InterpolationTier::Sinc, 2000000}};
    for (const auto& run : runs) {
        for (double ratio : {44100.0 / 48000.0, 1.0 / 3.0, 1.9999999}) {
            const uint64_t step = stepFromRatio(ratio);
            const SourcePosition start{1234567, 0x9E3779B9u};
            const SourcePosition expected = advanced(start, step, run.frames);

            // The position is global; each call reads from a small window re-based at the current frame.
            const int maxBlock = 4099;
            const int64_t guard = kMaxKernelExtent + 2;
            const std::vector<float> window = noise(size_t(maxBlock * 2 + 2 * guard + 8), 5);
            std::vector<float> out(maxBlock);
            std::uniform_int_distribution<int> blockDist(0, maxBlock);
            SourcePosition global = start;
            for (uint64_t done = 0; done < run.frames;) {
                const int block = int(std::min<uint64_t>(uint64_t(blockDist(rng)), run.frames - done));
                SourcePosition local{guard, global.frac};
                resample(run.tier, window.data(), 1, local, step, out.data(), nullptr, block);
                global.frame += local.frame - guard;
                global.frac = local.frac;
                done += uint64_t(block);
            }
            INFO(toString(run.tier) << " ratio " << ratio << " frames " << run.frames);
            CHECK(global.frame == expected.frame);
            CHECK(global.frac == expected.frac);
        }
    }
}

TEST_CASE("resampled sine keeps its pitch within 0.01 cent", "[dsp]") {
    for (InterpolationTier tier : kTiers) {
        for (double pitch : {0.5, 0.75, 1.0, 1.25992105, 1.5, 2.0, 3.7}) {
            const dsp::ToneSetup setup{
                .tier = tier, .toneHz = 1000.0, .pitch = pitch, .outputFrames = 480000};
            const double cents = dsp::measurePitchErrorCents(setup);
            INFO(toString(tier) << " pitch " << pitch << " error " << cents << " cent");
            CHECK(std::abs(cents) < 0.01);
            CHECK(std::abs(cents) < 1e-5); // measured below 4e-7: the step is exact to 2^-32 frame
        }
    }
}

TEST_CASE("SINAD of each tier, 44.1 to 48 kHz", "[dsp]") {
    const struct {
        InterpolationTier tier;
        double toneHz;
        double minSinadDb;  // amplitude and phase fitted
        double minStrictDb; // against the exact ideal
    } cases[] = {
        {InterpolationTier::Linear, 1000, 62, 54},  {InterpolationTier::Linear, 5000, 33, 26},
        {InterpolationTier::Linear, 10000, 20, 14}, {InterpolationTier::Cubic, 1000, 109, 102},
        {InterpolationTier::Cubic, 5000, 54, 47},   {InterpolationTier::Cubic, 10000, 30, 24},
        {InterpolationTier::Sinc, 1000, 107, 101},  {InterpolationTier::Sinc, 5000, 107, 107},
        {InterpolationTier::Sinc, 10000, 103, 103}, {InterpolationTier::Sinc, 15000, 97, 95},
        {InterpolationTier::Sinc, 17640, 94, 92},
    };
    for (const auto& c : cases) {
        for (int channels : {1, 2}) {
            const dsp::ToneQuality q =
                dsp::measureToneQuality({.tier = c.tier, .toneHz = c.toneHz, .channels = channels});
            INFO(toString(c.tier) << " " << c.toneHz << " Hz channels " << channels << ": SINAD " << q.sinadDb
                                  << " dB, strict " << q.strictSinadDb << " dB, gain " << q.gainDb << " dB");
            CHECK(q.sinadDb >= c.minSinadDb);
            CHECK(q.strictSinadDb >= c.minStrictDb);
        }
    }
    // The brief's floors, stated once: cubic >= 89 dB at 1 kHz, sinc >= 90 dB up to 0.8 Nyquist.
    CHECK(dsp::measureSinadDb({.tier = InterpolationTier::Cubic, .toneHz = 1000}) >= 89.0);
    for (double hz : {1000.0, 5000.0, 10000.0, 17640.0})
        CHECK(dsp::measureSinadDb({.tier = InterpolationTier::Sinc, .toneHz = hz}) >= 90.0);
}

TEST_CASE("sinc passband is flat and stays clean when pitching", "[dsp]") {
    for (double hz : {20.0, 1000.0, 5000.0, 10000.0, 15000.0, 17640.0}) {
        const dsp::ToneQuality q = dsp::measureToneQuality({.tier = InterpolationTier::Sinc, .toneHz = hz});
        INFO(hz << " Hz gain " << q.gainDb << " dB");
        CHECK(std::abs(q.gainDb) < 0.001);
    }
    // Pitching up: the cutoff follows the step; tones below 0.7 of the output Nyquist stay clean and flat.
    for (double pitch : {1.05, 1.5, 2.0, 4.0, 9.0}) {
        const double outputHz = 0.7 * 24000.0;
        const dsp::ToneQuality q = dsp::measureToneQuality(
            {.tier = InterpolationTier::Sinc, .toneHz = outputHz / pitch, .pitch = pitch});
        INFO("pitch " << pitch << ": SINAD " << q.sinadDb << " dB, gain " << q.gainDb << " dB");
        CHECK(q.sinadDb >= 95.0);
        CHECK(std::abs(q.gainDb) < 0.001);
    }
}

TEST_CASE("only sinc rejects aliases when pitching up", "[dsp]") {
    for (double sourceRate : {44100.0, 48000.0}) {
        for (InterpolationTier tier : kTiers) {
            const dsp::AliasRejection a = dsp::measureAliasRejection(
                {.tier = tier, .sourceRate = sourceRate, .toneHz = 15000.0, .pitch = 2.0});
            INFO(toString(tier) << " source " << sourceRate << ": image " << a.imageDb << " dB, total "
                                << a.totalDb << " dB");
            // The 30 kHz image folds to 18 kHz at 48 kHz.
            CHECK(a.foldedCyclesPerFrame == Approx(18000.0 / 48000.0).margin(1e-6));
            if (tier == InterpolationTier::Sinc) {
                CHECK(a.imageDb >= 95.0);
                CHECK(a.totalDb >= 95.0);
                CHECK(a.imageDb >= 80.0); // the requirement
            } else {
                // Polynomial kernels reject no aliasing: the image is within a few dB of the tone.
                CHECK(a.imageDb < 6.0);
            }
        }
    }
    // Up to the stretch cap (step 10) the image 0.625 of the output rate stays >= 95 dB down; beyond it the
    // kernel cannot follow the step and aliases (documented in dsp/SincTable.h).
    for (double step : {1.3, 3.0, 6.0, 9.9}) {
        const dsp::AliasRejection a = dsp::measureAliasRejection({.tier = InterpolationTier::Sinc,
                                                                  .sourceRate = 48000.0,
                                                                  .toneHz = 0.625 * 48000.0 / step,
                                                                  .pitch = step});
        INFO("step " << step << ": image " << a.imageDb << " dB");
        CHECK(a.imageDb >= 95.0);
    }
    const dsp::AliasRejection capped = dsp::measureAliasRejection({.tier = InterpolationTier::Sinc,
                                                                   .sourceRate = 48000.0,
                                                                   .toneHz = 0.625 * 48000.0 / 16.0,
                                                                   .pitch = 16.0});
    CHECK(capped.imageDb < 10.0);
}

TEST_CASE("large steps stay finite and inside the kernel extent", "[dsp]") {
    const int frames = 64;
    const int64_t guard = kMaxKernelExtent;
    const std::vector<float> src = noise(size_t((frames * 16 + 2 * guard + 8) * 2), 9);
    for (InterpolationTier tier : kTiers) {
        for (int channels : {1, 2}) {
            std::vector<float> l(frames), r(frames);
            SourcePosition pos{guard, 0xFFFFFFFFu};
            resample(tier, src.data(), channels, pos, kMaxStep, l.data(), r.data(), frames);
            bool finite = true;
            for (int n = 0; n < frames; ++n)
                finite = finite && std::isfinite(l[size_t(n)]);
            CHECK(finite);
            const SourcePosition expected = advanced({guard, 0xFFFFFFFFu}, kMaxStep, frames);
            CHECK(pos.frame == expected.frame);
            CHECK(pos.frac == expected.frac);
        }
    }
}

TEST_CASE("scalar, SSE2 and AVX paths render bit-identically", "[dsp]") {
    const dsp::SimdPath widest = dsp::activeSimdPath();
    INFO("widest path on this machine: " << dsp::toString(widest));
    for (InterpolationTier tier : kTiers) {
        for (int channels : {1, 2}) {
            for (double ratio : {0.41, 44100.0 / 48000.0, 1.0, 1.07, 1.8375, 3.3, 12.0}) {
                const uint64_t step = stepFromRatio(ratio);
                const int frames = 517;
                const int64_t guard = kMaxKernelExtent + 2;
                const std::vector<float> src =
                    noise(size_t((int64_t(frames * ratio) + 2 * guard + 8) * channels), 21);
                std::vector<float> reference[2];
                for (dsp::SimdPath path : {dsp::SimdPath::Scalar, dsp::SimdPath::Sse2, dsp::SimdPath::Avx}) {
                    dsp::setSimdPathLimit(path);
                    std::vector<float> l(frames), r(frames);
                    SourcePosition pos{guard, 0x7654321u};
                    resample(tier, src.data(), channels, pos, step, l.data(), r.data(), frames);
                    if (path == dsp::SimdPath::Scalar) {
                        reference[0] = l;
                        reference[1] = r;
                        continue;
                    }
                    INFO(toString(tier) << " channels " << channels << " ratio " << ratio << " path "
                                        << dsp::toString(dsp::activeSimdPath()));
                    CHECK(bitEqual(l, reference[0]));
                    if (channels == 2) CHECK(bitEqual(r, reference[1]));
                }
            }
        }
    }
    dsp::setSimdPathLimit(dsp::SimdPath::Avx);
    CHECK(dsp::activeSimdPath() == widest);
}

TEST_CASE("a source window of exactly the extent is enough (AddressSanitizer checks the reads)", "[dsp]") {
    for (InterpolationTier tier : kTiers) {
        for (int channels : {1, 2}) {
            for (double ratio : {0.5, 44100.0 / 48000.0, 1.0, 1.5, 2.0, 9.7, 16.0}) {
                const uint64_t step = std::min(stepFromRatio(ratio), kMaxStep);
                const KernelExtent e = kernelExtent(tier, step);
                const int frames = 203;
                const SourcePosition start{0, 0xABCDEF01u};
                const SourcePosition last = advanced(start, step, frames - 1);
                // Exactly frames [start.frame - before, last.frame + after], on the heap.
                const int64_t count = last.frame + e.after + e.before + 1;
                std::vector<float> window = noise(size_t(count * channels), 13);
                SourcePosition pos{start.frame + e.before, start.frac};
                std::vector<float> l(frames), r(frames);
                resample(tier, window.data(), channels, pos, step, l.data(), r.data(), frames);
                bool finite = true;
                for (int n = 0; n < frames; ++n)
                    finite = finite && std::isfinite(l[size_t(n)]);
                INFO(toString(tier) << " channels " << channels << " ratio " << ratio);
                CHECK(finite);
            }
        }
    }
}
