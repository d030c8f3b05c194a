// segue bench stretch [--json FILE] [--quick]: per quality setting (fast = R2, finer = R3, short = R3 short
// window), the cost of pre-rendering a loop (multiple of real time per channel) next to its errors:
//   length error   |frames - round(L)| of the rendered loop (must be 0)
//   pitch error    a 441 Hz sine loop shifted +3 semitones and stretched, frequency by least squares (cents)
//   onset error    a click loop (one click per beat) stretched: first crossing of half the peak near each
//                  expected beat round(k x beatFrames) (mean and largest |error|, frames)
//   spectral dist  the stretched click+tone loop against the same material synthesised natively at the
//                  target tempo: mean over STFT frames of the RMS log-magnitude difference (dB)
//   seam score     largest |second difference| at the wrap over the loop's 99.9th percentile (< 1: no click)
// Material: 8 beats of 4/4 at 120 bpm, 44.1 kHz mono (4 s); targets 100 and 140 bpm.
// Along a tempo ramp (prepareLoopAlongTempo): the click loop laid along 100 -> 140 bpm over its 8 beats,
// then 8 beats held; length error against the clock's frame of beat 16 and onset error against the
// clock's frame of every beat.
//
// Threads: runs on the CLI's [control] thread.

#include "BenchCheck.h"
#include "Commands.h"

#include "dsp/SignalAnalysis.h"

#include "segue/music/loops/LoopStretch.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace segue::cli {

namespace {

using namespace segue::music;

constexpr int kRate = 44100;
constexpr int kBeats = 8;
constexpr double kSourceBpm = 120.0;
constexpr double kTargets[] = {100.0, 140.0};
constexpr double kPi = std::numbers::pi;

int64_t beatFrames(double bpm) {
    return std::llround(60.0 * kRate / bpm);
}

// Clicks (a 2 ms decaying 3 kHz burst) on every beat over a quiet 441 Hz tone, at `bpm`, loop length
// round(L).
std::vector<float> clickLoop(double bpm) {
    const double exact = exactLoopFrames(kBeats, bpm, kRate);
    const int64_t frames = std::llround(exact);
    std::vector<float> x(static_cast<size_t>(frames));
    for (int64_t n = 0; n < frames; ++n)
        x[size_t(n)] = float(0.05 * std::sin(2.0 * kPi * 441.0 * double(n) / kRate));
    for (int b = 0; b < kBeats; ++b) {
        const int64_t at = std::llround(double(b) * exact / kBeats);
        for (int i = 0; i < 200 && at + i < frames; ++i)
            x[size_t(at + i)] += float(0.8 * std::exp(-i / 30.0) * std::sin(2.0 * kPi * 3000.0 * i / kRate));
    }
    return x;
}

// Partials with whole cycles in the loop and a slow LoFo: a pad-like tonal loop.
std::vector<float> tonalLoop(int64_t frames) {
    std::vector<float> x(static_cast<size_t>(frames));
    const double cycles[][2] = {{440.0 * 4, 0.4}, {659.0 * 4, 0.2}, {880.0 * 4, 0.12}, {1319.0 * 4, 0.08}};
    for (int64_t n = 0; n < frames; ++n) {
        const double p = double(n) / double(frames);
        double v = 0.0;
        for (const auto& c : cycles)
            v += c[1] * std::sin(2.0 * kPi * std::fmod(c[0] * p, 1.0));
        x[size_t(n)] = float(v * (0.8 + 0.2 * std::sin(2.0 * kPi * 2.0 * p)));
    }
    return x;
}

LoopSource source(std::vector<float> x, std::optional<int> root) {
    LoopMetadata m;
    m.path = "<bench>";
    m.sampleRate = kRate;
    m.channels = 1;
    m.chunk = LoopChunk::Acid;
    m.kind = LoopKind::Loop;
    m.beats = kBeats;
    m.rootNote = root;
    return makeLoopSource(std::move(x), m);
}

double seamScore(const std::vector<float>& x) {
    const int64_t frames = int64_t(x.size());
    auto at = [&](int64_t i) { return double(x[size_t(((i % frames) + frames) % frames)]); };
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

void fft(std::vector<std::complex<double>>& a) {
    const size_t n = a.size();
    for (size_t i = 1, j = 0; i < n; ++i) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1)
            j ^= bit;
        j ^= bit;
        if (i < j) std::swap(a[i], a[j]);
    }
    for (size_t len = 2; len <= n; len <<= 1) {
        const std::complex<double> w = std::polar(1.0, -2.0 * kPi / double(len));
        for (size_t i = 0; i < n; i += len) {
            std::complex<double> wk = 1.0;
            for (size_t k = 0; k < len / 2; ++k, wk *= w) {
                const auto u = a[i + k], v = a[i + k + len / 2] * wk;
                a[i + k] = u + v;
                a[i + k + len / 2] = u - v;
            }
        }
    }
}

// Mean over 2048-point Hann frames (hop 512) of the RMS difference of log magnitudes (floor -100 dB).
double spectralDistanceDb(const std::vector<float>& a, const std::vector<float>& b) {
    constexpr size_t kSize = 2048, kHop = 512;
    const size_t frames = std::min(a.size(), b.size());
    double total = 0.0;
    int count = 0;
    std::vector<std::complex<double>> fa(kSize), fb(kSize);
    for (size_t start = 0; start + kSize <= frames; start += kHop) {
        for (size_t i = 0; i < kSize; ++i) {
            const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * double(i) / kSize);
            fa[i] = w * a[start + i];
            fb[i] = w * b[start + i];
        }
        fft(fa);
        fft(fb);
        double sum = 0.0;
        for (size_t k = 1; k < kSize / 2; ++k) {
            const double da = 20.0 * std::log10(std::max(std::abs(fa[k]), 1e-5));
            const double db = 20.0 * std::log10(std::max(std::abs(fb[k]), 1e-5));
            sum += (da - db) * (da - db);
        }
        total += std::sqrt(sum / (kSize / 2 - 1));
        ++count;
    }
    return count ? total / count : 0.0;
}

// The first frame within `radius` of `expected` whose magnitude exceeds half the window's peak; -1 if none.
int64_t onsetNear(const std::vector<float>& y, int64_t expected, int64_t radius) {
    const int64_t from = std::max<int64_t>(0, expected - radius);
    const int64_t to = std::min<int64_t>(int64_t(y.size()), expected + radius);
    float peak = 0.0f;
    for (int64_t i = from; i < to; ++i)
        peak = std::max(peak, std::abs(y[size_t(i)]));
    for (int64_t i = from; i < to; ++i)
        if (std::abs(y[size_t(i)]) > 0.5f * peak) return i;
    return -1;
}

struct QualityResult {
    StretchQuality quality{};
    double realTimePerChannel = 0.0;
    int64_t lengthErrorFrames = 0;
    double pitchErrorCents = 0.0;
    double onsetMeanFrames = 0.0, onsetMaxFrames = 0.0;
    double spectralDistanceDb = 0.0;
    double seamScore = 0.0;
    int stretched = 0;         // targets the stretcher produced all three loops for
    double minOutputRms = 1.0; // quietest stretched tonal loop
};

QualityResult measure(StretchQuality quality, bool quick) {
    QualityResult r;
    r.quality = quality;
    const LoopSource tonal = source(tonalLoop(std::llround(exactLoopFrames(kBeats, kSourceBpm, kRate))), 57);
    const LoopSource clicks = source(clickLoop(kSourceBpm), std::nullopt);
    std::vector<float> sine(static_cast<size_t>(std::llround(exactLoopFrames(kBeats, kSourceBpm, kRate))));
    for (size_t n = 0; n < sine.size(); ++n)
        sine[n] = float(0.5 * std::sin(2.0 * kPi * 441.0 * double(n) / kRate));
    const LoopSource sineSource = source(std::move(sine), 57);

    double outputSeconds = 0.0, wallSeconds = 0.0;
    for (double target : kTargets) {
        const int runs = quick ? 1 : 3;
        double best = 1e30;
        std::shared_ptr<const PreparedLoop> loop;
        for (int run = 0; run < runs; ++run) {
            LoopCache cache; // empty: every run stretches
            const auto t0 = std::chrono::steady_clock::now();
            auto prepared = prepareLoop(tonal, target, Transpose::bySemitones(2.0), quality, cache);
            best =
                std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            if (prepared) loop = *prepared;
        }
        if (!loop) continue;
        {
            double sum = 0.0;
            for (float x : *loop->audio)
                sum += double(x) * double(x);
            r.minOutputRms = std::min(
                r.minOutputRms, loop->audio->empty() ? 0.0 : std::sqrt(sum / double(loop->audio->size())));
        }
        int produced = 1;
        outputSeconds += double(loop->frames) / kRate;
        wallSeconds += best;
        r.lengthErrorFrames = std::max<int64_t>(
            r.lengthErrorFrames,
            std::abs(int64_t(loop->audio->size()) - std::llround(exactLoopFrames(kBeats, target, kRate))));
        r.seamScore = std::max(r.seamScore, seamScore(*loop->audio));

        LoopCache cache;
        if (auto shifted = prepareLoop(sineSource, target, Transpose::bySemitones(3.0), quality, cache)) {
            ++produced;
            const auto& y = *(*shifted)->audio;
            const double expected = 441.0 * std::exp2(3.0 / 12.0) / kRate;
            const int64_t skip = int64_t(y.size()) / 8;
            const double f =
                dsp::estimateFrequency(y.data() + skip, int64_t(y.size()) - 2 * skip, expected, 4096);
            r.pitchErrorCents = std::max(r.pitchErrorCents, std::abs(1200.0 * std::log2(f / expected)));
        }
        if (auto stretched = prepareLoop(clicks, target, Transpose::none(), quality, cache)) {
            ++produced;
            const auto& y = *(*stretched)->audio;
            const double exact = exactLoopFrames(kBeats, target, kRate);
            double sum = 0.0, worst = 0.0;
            for (int b = 0; b < kBeats; ++b) {
                // The first crossing of half the local peak within a quarter beat of the expected onset.
                const int64_t expected = std::llround(double(b) * exact / kBeats);
                const int64_t found = onsetNear(y, expected, beatFrames(target) / 4);
                const double error =
                    found < 0 ? double(beatFrames(target) / 4) : std::abs(double(found - expected));
                sum += error;
                worst = std::max(worst, error);
            }
            r.onsetMeanFrames = std::max(r.onsetMeanFrames, sum / kBeats);
            r.onsetMaxFrames = std::max(r.onsetMaxFrames, worst);
            r.spectralDistanceDb = std::max(r.spectralDistanceDb, spectralDistanceDb(y, clickLoop(target)));
        }
        if (produced == 3) ++r.stretched;
    }
    r.realTimePerChannel = wallSeconds > 0.0 ? outputSeconds / wallSeconds : 0.0;
    return r;
}

struct RampResult {
    StretchQuality quality{};
    double realTimePerChannel = 0.0;
    int64_t lengthErrorFrames = 0;
    double onsetMeanFrames = 0.0, onsetMaxFrames = 0.0;
    int64_t frames = 0; // 0: the stretcher produced nothing
};

RampResult measureRamp(StretchQuality quality) {
    RampResult r;
    r.quality = quality;
    const LoopSource clicks = source(clickLoop(kSourceBpm), std::nullopt);
    auto tempo = TempoMap::create({{0.0, 100.0, 140.0, double(kBeats)}});
    if (!tempo) return r;
    constexpr double kRampBeats = 2.0 * kBeats;
    LoopCache cache;
    const auto t0 = std::chrono::steady_clock::now();
    auto laid = prepareLoopAlongTempo(clicks, *tempo, 0.0, kRampBeats, Transpose::none(), quality, cache);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!laid) return r;
    const auto& y = *(*laid)->audio;
    const MusicClock clock(*tempo, MeterMap{}, kRate, 0, 0.0);
    r.frames = int64_t(y.size());
    r.realTimePerChannel = wall > 0.0 ? double(y.size()) / kRate / wall : 0.0;
    r.lengthErrorFrames = std::abs(int64_t(y.size()) - clock.frameOfBeat(kRampBeats));
    double sum = 0.0;
    for (int b = 0; b < int(kRampBeats); ++b) {
        const int64_t expected = clock.frameOfBeat(b);
        const int64_t quarter = (clock.frameOfBeat(b + 1) - expected) / 4;
        const int64_t found = onsetNear(y, expected, quarter);
        const double error = found < 0 ? double(quarter) : std::abs(double(found - expected));
        sum += error;
        r.onsetMaxFrames = std::max(r.onsetMaxFrames, error);
    }
    r.onsetMeanFrames = sum / kRampBeats;
    return r;
}

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(colon + 2);
        }
    return "unknown";
}

struct BenchArgs {
    std::string json;
    bool quick = false;
    std::vector<std::string> qualities{"fast", "finer", "short"};
};

int runBench(const BenchArgs& args) {
    std::vector<StretchQuality> qualities;
    for (const std::string& name : args.qualities) {
        auto q = parseStretchQuality(name);
        if (!q)
            return std::fprintf(stderr, "segue bench stretch: --quality: %s\n", q.error().message.c_str()), 2;
        qualities.push_back(*q);
    }
    std::vector<QualityResult> results;
    for (StretchQuality q : qualities)
        results.push_back(measure(q, args.quick));
    std::printf(
        "loop stretch: 8 beats 4/4 at 120 bpm, 44.1 kHz mono -> 100 and 140 bpm (worst of the two)\n");
    std::printf("%-7s | %12s | %10s | %11s | %17s | %13s | %10s\n", "quality", "x realtime/ch", "length err",
                "pitch cents", "onset mean/max fr", "spectral dB", "seam score");
    for (const QualityResult& r : results)
        std::printf("%-7s | %13.1f | %10lld | %11.4f | %8.1f / %6.0f | %13.2f | %10.3f\n",
                    toString(r.quality), r.realTimePerChannel, static_cast<long long>(r.lengthErrorFrames),
                    r.pitchErrorCents, r.onsetMeanFrames, r.onsetMaxFrames, r.spectralDistanceDb,
                    r.seamScore);
    std::vector<RampResult> ramps;
    for (StretchQuality q : qualities)
        ramps.push_back(measureRamp(q));
    std::printf("\nalong a tempo ramp: the click loop laid along 100 -> 140 bpm over 8 beats, then 8 held\n");
    std::printf("%-7s | %12s | %10s | %17s\n", "quality", "x realtime/ch", "length err", "onset mean/max fr");
    for (const RampResult& r : ramps)
        std::printf("%-7s | %13.1f | %10lld | %8.1f / %6.0f\n", toString(r.quality), r.realTimePerChannel,
                    static_cast<long long>(r.lengthErrorFrames), r.onsetMeanFrames, r.onsetMaxFrames);
    std::printf("SoundTouch: not installed (libsoundtouch-dev), not compared\n");
    // The checks: the stretcher ran for every target and produced loops of the right length, at the right
    // pitch and level, with onsets near the beats.
    BenchChecks checks("stretch");
    for (const QualityResult& r : results) {
        const std::string q = toString(r.quality);
        checks.expect(r.stretched == int(std::size(kTargets)),
                      q + ": the stretcher produced every loop for " + std::to_string(r.stretched) + " of " +
                          std::to_string(std::size(kTargets)) + " tempi");
        checks.expect(r.lengthErrorFrames == 0,
                      q + ": length error " + std::to_string(r.lengthErrorFrames) + " frames (expected 0)");
        checks.expect(r.pitchErrorCents < 20.0,
                      q + ": pitch error " + std::to_string(r.pitchErrorCents) + " cents (expected < 20)");
        checks.expect(r.minOutputRms > 0.05, q + ": stretched loop RMS " + std::to_string(r.minOutputRms) +
                                                 " (expected > 0.05, not silence)");
        checks.expect(r.onsetMaxFrames < double(beatFrames(140.0)) / 4.0,
                      q + ": every onset found within a quarter beat (max " +
                          std::to_string(r.onsetMaxFrames) + " frames)");
    }
    for (const RampResult& r : ramps) {
        const std::string q = toString(r.quality);
        checks.expect(r.frames > 0 && r.lengthErrorFrames == 0,
                      q + " along the ramp: " + std::to_string(r.frames) + " frames, length error " +
                          std::to_string(r.lengthErrorFrames) + " (expected 0)");
    }

    if (!args.json.empty()) {
        nlohmann::json doc;
        doc["benchmark"] = "stretch";
        doc["machine"] = cpuModel();
        doc["date"] = [] {
            char text[32];
            const std::time_t now = std::time(nullptr);
            std::strftime(text, sizeof text, "%Y-%m-%d", std::gmtime(&now));
            return std::string(text);
        }();
        doc["material"] = {
            {"beats", kBeats}, {"sourceBpm", kSourceBpm}, {"sampleRate", kRate}, {"targets", kTargets}};
        for (const QualityResult& r : results)
            doc["qualities"].push_back({{"quality", toString(r.quality)},
                                        {"realTimeMultiplePerChannel", r.realTimePerChannel},
                                        {"lengthErrorFrames", r.lengthErrorFrames},
                                        {"pitchErrorCents", r.pitchErrorCents},
                                        {"onsetErrorMeanFrames", r.onsetMeanFrames},
                                        {"onsetErrorMaxFrames", r.onsetMaxFrames},
                                        {"spectralDistanceDb", r.spectralDistanceDb},
                                        {"seamClickScore", r.seamScore}});
        for (const RampResult& r : ramps)
            doc["alongTempoRamp"].push_back({{"quality", toString(r.quality)},
                                             {"realTimeMultiplePerChannel", r.realTimePerChannel},
                                             {"lengthErrorFrames", r.lengthErrorFrames},
                                             {"onsetErrorMeanFrames", r.onsetMeanFrames},
                                             {"onsetErrorMaxFrames", r.onsetMaxFrames}});
        doc["soundtouch"] = nullptr;
        doc["checks"] = checks.json();
        std::ofstream(args.json) << doc.dump(2) << "\n";
    }
    return checks.finish();
}

void addBenchStretchCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<BenchArgs>();
    CLI::App* cmd = app.add_subcommand("stretch", "Loop stretching per quality: speed against length, pitch, "
                                                  "onset, spectral and seam errors");
    cmd->add_option("--json", args->json, "Also write the results as JSON");
    cmd->add_flag("--quick", args->quick, "One timing run instead of three");
    cmd->add_option("--quality", args->qualities, "Qualities to measure (default: fast finer short)");
    cmd->callback([args, &exitCode] { exitCode = runBench(*args); });
}

const CommandRegistration kBenchStretchRegistration{"bench", 30, addBenchStretchCommand};

} // namespace

} // namespace segue::cli
