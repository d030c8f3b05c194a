// segue bench binaural [--json FILE] [--quick] [--no-openal]: what a binaural voice costs and how close it
// is to the data, next to OpenAL Soft's HRTF mode doing the same work (BenchBinaural.h).
//
// Workload (48 kHz, MIT KEMAR, 128-tap filters): N voices (1, 64, 1024) of white noise (one looped second,
// each voice at its own offset, gain 1 / sqrt(N)), mixed to one stereo buffer, every voice circling the
// head (0.25 .. 0.75 turns a second, elevation swinging +-29 degrees). Every 128 frames each voice gets a
// new direction and crossfades to it over the next 128 (moving), or keeps its first (static). Segue:
// BinauralRenderer::setTarget + render per voice (the filter interpolation is inside the timed part);
// OpenAL Soft: a loopback device with ALC_HRTF_SOFT, its sources repositioned with alSource3f every 128
// frames (those calls timed apart) and alcRenderSamplesSOFT per 128 frames (its HRTF coefficient update,
// fade and mixing, timed). Both read the same mono buffer at pitch 1. Thread CPU time, fastest of 3 runs.
//
// Checks before a figure is reported (BenchCheck.h): Segue's output energy in each ear within 0.5 dB of
// the sum over voices and 128-frame windows of the window's input energy times the interpolated filter
// energy of the voice's direction (every voice really rendered through its filter); both ears non-silent
// for both renderers; OpenAL's HRTF really on (its ITD at 90 degrees above 20 frames); Segue's render
// within -100 dB of its double-precision model; the FFT form of the same convolution within -80 dB of it.
//
// Direct against FFT: the same moving voices through a partitioned (overlap-save) convolution with
// kissfft: real FFTs of the smallest power of two that holds a hop of 128 frames (one per target) and the
// filter with its whole delay folded in (512 points for 128 taps), one forward FFT of the input and four
// inverse FFTs (two ears, old and new filter) per hop plus two forward FFTs of the new filters: the cost per
// voice-frame beside the direct form's.
#include "BenchBinaural.h"

#include "BenchBinauralAccuracy.h"
#include "BenchClock.h"
#include "BinauralOpenAl.h"
#include "Commands.h"

#include "segue/core/Threading.h"
#include "segue/core/spatial/BinauralRenderer.h"

#include <CLI/CLI.hpp>
#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>

namespace segue::cli {

using namespace segue::spatial;

namespace {

constexpr int kRate = 48000;
constexpr int kGrid = 128;  // frames between targets, and the crossfade
constexpr int kBlock = 512; // frames a voice renders per engine block (4 targets)
constexpr int kSignalFrames = kRate;

enum class Motion { Moving, Static };

std::vector<float> noiseSignal() {
    std::mt19937 random(1);
    std::uniform_real_distribution<float> noise(-0.5f, 0.5f);
    std::vector<float> s(size_t(kSignalFrames + kBlock));
    for (int n = 0; n < kSignalFrames; ++n)
        s[size_t(n)] = noise(random);
    std::copy(s.begin(), s.begin() + kBlock, s.begin() + kSignalFrames); // wrap guard
    return s;
}

int offsetOf(int voice) {
    return int((int64_t(voice) * 7919) % kSignalFrames);
}

// Voice v's direction at target u (every kGrid frames).
Vec3 voiceDirection(int v, int64_t u, Motion motion) {
    if (motion == Motion::Static) u = 0;
    const double t = double(u) * kGrid / kRate;
    const double phase = std::fmod(v * 0.6180339887, 1.0), rate = 0.25 + 0.5 * std::fmod(v * 0.41421356, 1.0);
    const double azimuth = 2.0 * std::numbers::pi * (phase + rate * t);
    const double elevation = 0.5 * std::sin(2.0 * std::numbers::pi * (0.1 * t + v * 0.37));
    return Hrtf::directionFromAngles(azimuth, elevation);
}

int64_t updatesFor(int voices, bool quick) {
    const double voiceFrames = quick ? 1.5e6 : 1.5e7;
    return std::max<int64_t>(16, int64_t(voiceFrames / voices / kBlock) * (kBlock / kGrid));
}

struct Timing {
    double nsPerVoiceFrame = 0.0;
    double updateNsPerVoiceFrame = 0.0; // OpenAL: alSource3f
    double rmsDb[2] = {-300.0, -300.0};
    double energy[2] = {0.0, 0.0}, expected[2] = {0.0, 0.0};
    int sources = 0;
};

double dbOf(double energy, double frames) {
    return 10.0 * std::log10(std::max(energy / frames, 1e-30));
}

// The interpolated filter energy of one ear at a direction (the level check's model).
double filterEnergy(const Hrtf& h, const Vec3& d, Ear ear) {
    const HrtfWeights w = h.weights(d);
    double e = 0.0;
    for (int k = 0; k < 3; ++k)
        e += w.weight[size_t(k)] * h.alignedEnergy(w.measurement[size_t(k)], ear, 0);
    return e;
}

Timing benchSegue(const std::shared_ptr<const Hrtf>& hrtf, int voices, Motion motion, bool quick) {
    std::vector<float> signal = noiseSignal();
    const float gain = float(1.0 / std::sqrt(double(voices)));
    for (float& s : signal)
        s *= gain;
    std::vector<BinauralRenderer> renderers(static_cast<size_t>(voices));
    for (BinauralRenderer& r : renderers)
        (void)r.prepare(hrtf);
    std::vector<float> left(kBlock), right(kBlock);
    std::vector<Vec3> directions(size_t(voices) * (kBlock / kGrid));
    const int64_t updates = updatesFor(voices, quick);
    const int runs = quick ? 1 : 3;
    Timing best;
    best.nsPerVoiceFrame = 1e30;
    int64_t u = 0;
    ScopedAudioThread audio;
    for (int run = -1; run < runs; ++run) { // run -1: warm-up
        Timing t;
        double seconds = 0.0;
        const int64_t blocks = run < 0 ? 4 : updates / (kBlock / kGrid);
        for (int64_t b = 0; b < blocks; ++b, u += kBlock / kGrid) {
            for (int v = 0; v < voices; ++v)
                for (int g = 0; g < kBlock / kGrid; ++g)
                    directions[size_t(v) * (kBlock / kGrid) + size_t(g)] = voiceDirection(v, u + g, motion);
            std::fill(left.begin(), left.end(), 0.0f);
            std::fill(right.begin(), right.end(), 0.0f);
            const double t0 = threadCpuSeconds();
            for (int v = 0; v < voices; ++v) {
                BinauralRenderer& r = renderers[size_t(v)];
                for (int g = 0; g < kBlock / kGrid; ++g) {
                    const int position = int((offsetOf(v) + (u + g) * kGrid) % kSignalFrames);
                    r.setTarget(directions[size_t(v) * (kBlock / kGrid) + size_t(g)], 1.4, kGrid);
                    r.render(signal.data() + position, left.data() + g * kGrid, right.data() + g * kGrid,
                             kGrid);
                }
            }
            seconds += threadCpuSeconds() - t0;
            if (run != 0) continue; // the level check on the first timed run
            for (int n = 0; n < kBlock; ++n) {
                t.energy[0] += double(left[size_t(n)]) * left[size_t(n)];
                t.energy[1] += double(right[size_t(n)]) * right[size_t(n)];
            }
            for (int v = 0; v < voices; ++v)
                for (int g = 0; g < kBlock / kGrid; ++g) {
                    const int position = int((offsetOf(v) + (u + g) * kGrid) % kSignalFrames);
                    double window = 0.0;
                    for (int n = 0; n < kGrid; ++n)
                        window += double(signal[size_t(position + n)]) * signal[size_t(position + n)];
                    const Vec3& d = directions[size_t(v) * (kBlock / kGrid) + size_t(g)];
                    for (int ear = 0; ear < 2; ++ear)
                        t.expected[ear] += window * filterEnergy(*hrtf, d, Ear(ear));
                }
        }
        if (run < 0) continue;
        t.nsPerVoiceFrame = seconds * 1e9 / (double(voices) * double(blocks) * kBlock);
        if (run == 0) {
            for (int ear = 0; ear < 2; ++ear)
                t.rmsDb[ear] = dbOf(t.energy[ear], double(blocks) * kBlock);
            best = t;
        } else {
            best.nsPerVoiceFrame = std::min(best.nsPerVoiceFrame, t.nsPerVoiceFrame);
        }
    }
    best.sources = voices;
    return best;
}

Timing benchOpenAl(BinauralOpenAl& al, int voices, Motion motion, bool quick) {
    std::vector<float> signal = noiseSignal();
    signal.resize(kSignalFrames); // OpenAL loops the buffer itself
    std::vector<int> offsets(static_cast<size_t>(voices));
    for (int v = 0; v < voices; ++v)
        offsets[size_t(v)] = offsetOf(v);
    const float gain = float(1.0 / std::sqrt(double(voices)));
    const int64_t updates = updatesFor(voices, quick);
    Timing best;
    best.nsPerVoiceFrame = 1e30;
    for (int run = 0; run < (quick ? 1 : 3); ++run) {
        const auto r = al.run(
            signal, voices, gain, offsets, [motion](int v, int u) { return voiceDirection(v, u, motion); },
            kGrid, int(updates), 4096);
        const double voiceFrames = double(voices) * double(updates) * kGrid;
        if (r.renderSeconds * 1e9 / voiceFrames < best.nsPerVoiceFrame) {
            best.nsPerVoiceFrame = r.renderSeconds * 1e9 / voiceFrames;
            best.updateNsPerVoiceFrame = r.updateSeconds * 1e9 / voiceFrames;
            best.sources = r.sources;
            for (int ear = 0; ear < 2; ++ear) {
                double e = 0.0;
                for (size_t n = size_t(ear); n < r.kept.size(); n += 2)
                    e += double(r.kept[n]) * r.kept[n];
                best.rmsDb[ear] = dbOf(e, double(r.kept.size() / 2));
            }
        }
    }
    return best;
}

// ---- the same convolution by partitioned FFT (kissfft) ------------------------------------------------

class FftBinaural {
public:
    static constexpr int kHop = 128;
    // The FFT size: room for a hop and the longest filter with its whole delay folded in.
    static int sizeFor(const Hrtf& h) {
        int size = 2;
        while (size < kHop + h.filterFrames() + int(std::ceil(h.maxDelayFrames())) - 1)
            size *= 2;
        return size;
    }

    FftBinaural(const Hrtf& h, kiss_fftr_cfg forward, kiss_fftr_cfg inverse)
        : m_size(sizeFor(h)), m_bins(m_size / 2 + 1), m_h(h), m_forward(forward), m_inverse(inverse),
          m_input(size_t(m_size), 0.0f), m_taps(size_t(h.filterFrames())), m_filter(size_t(m_size)),
          m_x(size_t(m_bins)), m_y(size_t(m_bins)), m_out(size_t(m_size)) {
        for (auto& set : m_spectra)
            for (auto& ear : set)
                ear.assign(m_bins, kiss_fft_cpx{0.0f, 0.0f});
    }

    void setTarget(const Vec3& direction) {
        auto& set = m_first ? m_spectra[m_current] : m_spectra[1 - m_current];
        const HrtfWeights w = m_h.weights(direction);
        for (int ear = 0; ear < 2; ++ear) {
            int whole = 0;
            m_h.earFilter(w, Ear(ear), 1.0, m_taps.data(), whole);
            std::fill(m_filter.begin(), m_filter.end(), 0.0f);
            for (size_t n = 0; n < m_taps.size() && whole + n < size_t(m_size - kHop + 1); ++n)
                m_filter[size_t(whole) + n] = m_taps[n] / float(m_size);
            kiss_fftr(m_forward, m_filter.data(), set[ear].data());
        }
        m_fading = !m_first;
        m_first = false;
    }

    // One hop of kHop frames, added into left and right.
    void hop(const float* in, float* left, float* right) {
        std::copy(m_input.begin() + kHop, m_input.end(), m_input.begin());
        std::copy(in, in + kHop, m_input.end() - kHop);
        kiss_fftr(m_forward, m_input.data(), m_x.data());
        float* out[2] = {left, right};
        for (int ear = 0; ear < 2; ++ear) {
            convolve(m_spectra[m_current][ear]);
            if (!m_fading) {
                for (int n = 0; n < kHop; ++n)
                    out[ear][n] += m_out[size_t(m_size - kHop + n)];
                continue;
            }
            std::copy(m_out.end() - kHop, m_out.end(), m_faded.begin());
            convolve(m_spectra[1 - m_current][ear]);
            for (int n = 0; n < kHop; ++n) {
                const float g = float(double(n + 1) / double(kHop));
                const float a = m_faded[size_t(n)];
                out[ear][n] += a + g * (m_out[size_t(m_size - kHop + n)] - a);
            }
        }
        if (m_fading) m_current = 1 - m_current, m_fading = false;
    }

private:
    void convolve(const std::vector<kiss_fft_cpx>& h) {
        for (int k = 0; k < m_bins; ++k) {
            const kiss_fft_cpx x = m_x[size_t(k)], f = h[size_t(k)];
            m_y[size_t(k)] = {x.r * f.r - x.i * f.i, x.r * f.i + x.i * f.r};
        }
        kiss_fftri(m_inverse, m_y.data(), m_out.data());
    }

    const int m_size, m_bins; // FFT points, and the bins of a real FFT
    const Hrtf& m_h;
    kiss_fftr_cfg m_forward, m_inverse;
    std::vector<float> m_input, m_taps, m_filter, m_faded = std::vector<float>(kHop);
    std::vector<kiss_fft_cpx> m_spectra[2][2];
    std::vector<kiss_fft_cpx> m_x, m_y;
    std::vector<float> m_out;
    int m_current = 0;
    bool m_first = true, m_fading = false;
};

struct FftResult {
    double nsPerVoiceFrame = 0.0;
    double errorDb = 0.0; // against BinauralRenderer on the same input and targets
    int size = 0;         // FFT points
};

FftResult benchFft(const std::shared_ptr<const Hrtf>& hrtf, int voices, bool quick) {
    FftResult result;
    const int size = FftBinaural::sizeFor(*hrtf);
    result.size = size;
    kiss_fftr_cfg forward = kiss_fftr_alloc(size, 0, nullptr, nullptr);
    kiss_fftr_cfg inverse = kiss_fftr_alloc(size, 1, nullptr, nullptr);
    const std::vector<float> signal = noiseSignal();
    std::vector<FftBinaural> fft;
    for (int v = 0; v < voices; ++v)
        fft.emplace_back(*hrtf, forward, inverse);
    std::vector<float> left(kGrid), right(kGrid);
    // Accuracy: voice 0 through both forms for 64 hops.
    {
        FftBinaural one(*hrtf, forward, inverse);
        BinauralRenderer direct;
        (void)direct.prepare(hrtf);
        std::vector<float> l(kGrid), r(kGrid), dl(kGrid), dr(kGrid);
        double error = 0.0, energy = 0.0;
        for (int u = 0; u < 64; ++u) {
            std::fill(l.begin(), l.end(), 0.0f), std::fill(r.begin(), r.end(), 0.0f);
            std::fill(dl.begin(), dl.end(), 0.0f), std::fill(dr.begin(), dr.end(), 0.0f);
            const Vec3 d = voiceDirection(0, u, Motion::Moving);
            one.setTarget(d);
            one.hop(signal.data() + u * kGrid, l.data(), r.data());
            direct.setTarget(d, 1.4, kGrid);
            direct.render(signal.data() + u * kGrid, dl.data(), dr.data(), kGrid);
            for (int n = 0; n < kGrid; ++n) {
                error += (l[size_t(n)] - dl[size_t(n)]) * (l[size_t(n)] - dl[size_t(n)]) +
                         (r[size_t(n)] - dr[size_t(n)]) * (r[size_t(n)] - dr[size_t(n)]);
                energy += double(dl[size_t(n)]) * dl[size_t(n)] + double(dr[size_t(n)]) * dr[size_t(n)];
            }
        }
        result.errorDb = 10.0 * std::log10(std::max(error, 1e-300) / energy);
    }
    const int64_t updates = updatesFor(voices, quick);
    double best = 1e30;
    for (int run = 0; run < (quick ? 1 : 3); ++run) {
        double seconds = 0.0;
        for (int64_t u = 0; u < updates; ++u) {
            const double t0 = threadCpuSeconds();
            for (int v = 0; v < voices; ++v) {
                const int position = int((offsetOf(v) + u * kGrid) % kSignalFrames);
                fft[size_t(v)].setTarget(voiceDirection(v, u, Motion::Moving));
                fft[size_t(v)].hop(signal.data() + position, left.data(), right.data());
            }
            seconds += threadCpuSeconds() - t0;
        }
        best = std::min(best, seconds * 1e9 / (double(voices) * double(updates) * kGrid));
    }
    result.nsPerVoiceFrame = best;
    kiss_fftr_free(forward);
    kiss_fftr_free(inverse);
    return result;
}

nlohmann::json accuracyJson(const SofaAccuracy& a) {
    return {{"directions", a.directions},
            {"itd_error_mean_frames", a.itdMeanFrames},
            {"itd_error_max_frames", a.itdMaxFrames},
            {"ild_error_mean_db", a.ildMeanDb},
            {"ild_error_max_db", a.ildMaxDb},
            {"spectral_error_rms_db", a.spectralRmsDb},
            {"spectral_error_worst_direction_db", a.spectralMaxDb},
            {"itd_at_90_frames", a.itdAt90Frames}};
}

std::string fixed(double v, int decimals) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, v);
    return text;
}

} // namespace

nlohmann::json runBinauralBench(const BinauralBenchOptions& options, BenchChecks& checks) {
    auto loaded = Hrtf::load(options.sofa, {.sampleRate = kRate, .filterFrames = options.filterFrames});
    if (!checks.expect(bool(loaded),
                       "the SOFA file loads: " + (loaded ? options.sofa : loaded.error().describe())))
        return nullptr;
    const std::shared_ptr<const Hrtf> hrtf = *loaded;
    std::printf("segue bench binaural: 48 kHz, %s (%d directions, %d taps = %.2f ms), %d-frame blocks, a new "
                "direction every %d frames crossfaded over %d, white noise; thread CPU time, %s\n\n",
                options.sofa.c_str(), hrtf->measuredCount(), hrtf->filterFrames(),
                1000.0 * hrtf->filterFrames() / kRate, kBlock, kGrid, kGrid,
                options.quick ? "one run (quick)" : "fastest of 3 runs");
    BinauralOpenAl al;
    std::string alError;
    int maxVoices = 1;
    for (const int v : options.voices)
        maxVoices = std::max(maxVoices, v);
    const bool haveAl = options.openal && al.open(kRate, maxVoices + 8, alError);
    if (options.openal && !haveAl) std::printf("OpenAL Soft skipped: %s\n\n", alError.c_str());
    if (haveAl) std::printf("OpenAL Soft HRTF: %s\n\n", al.hrtfName().c_str());

    nlohmann::json report = {
        {"sample_rate", kRate}, {"sofa", options.sofa},   {"filter_frames", hrtf->filterFrames()},
        {"grid_frames", kGrid}, {"block_frames", kBlock}, {"openal_hrtf", haveAl ? al.hrtfName() : ""}};
    std::printf("%-8s %-7s %16s %16s %14s %10s\n", "voices", "motion", "Segue ns/vframe", "OpenAL ns/vframe",
                "OpenAL set ns", "Segue/OpenAL");
    nlohmann::json rows = nlohmann::json::array();
    for (const int voices : options.voices) {
        for (const Motion motion : {Motion::Moving, Motion::Static}) {
            const char* motionName = motion == Motion::Moving ? "moving" : "static";
            const Timing s = benchSegue(hrtf, voices, motion, options.quick);
            Timing o;
            if (haveAl) o = benchOpenAl(al, voices, motion, options.quick);
            std::printf("%-8d %-7s %16.2f %16s %14s %10s\n", voices, motionName, s.nsPerVoiceFrame,
                        haveAl ? fixed(o.nsPerVoiceFrame, 2).c_str() : "-",
                        haveAl ? fixed(o.updateNsPerVoiceFrame, 2).c_str() : "-",
                        haveAl ? fixed(s.nsPerVoiceFrame / o.nsPerVoiceFrame, 2).c_str() : "-");
            nlohmann::json row = {{"voices", voices},
                                  {"motion", motionName},
                                  {"segue_ns_per_voice_frame", s.nsPerVoiceFrame},
                                  {"segue_rms_dbfs", {s.rmsDb[0], s.rmsDb[1]}}};
            if (haveAl)
                row["openal"] = {{"ns_per_voice_frame", o.nsPerVoiceFrame},
                                 {"set_position_ns_per_voice_frame", o.updateNsPerVoiceFrame},
                                 {"sources", o.sources},
                                 {"rms_dbfs", {o.rmsDb[0], o.rmsDb[1]}},
                                 {"segue_over_openal", s.nsPerVoiceFrame / o.nsPerVoiceFrame}};
            rows.push_back(row);
            const std::string what = std::to_string(voices) + " " + motionName + " voices";
            for (int ear = 0; ear < 2; ++ear) {
                const double gotDb = 10.0 * std::log10(s.energy[ear] / s.expected[ear]);
                checks.expect(std::fabs(gotDb) < 0.5,
                              "Segue, " + what + ": " + (ear == 0 ? "left" : "right") + " ear energy " +
                                  fixed(gotDb, 3) +
                                  " dB from the voices' filtered input (expected within 0.5)");
            }
            checks.expect(s.rmsDb[0] > -60.0 && s.rmsDb[1] > -60.0,
                          "Segue, " + what + ": both ears non-silent: " + fixed(s.rmsDb[0], 1) + " / " +
                              fixed(s.rmsDb[1], 1) + " dBFS (expected > -60)");
            if (haveAl) {
                checks.expect(o.sources == voices, "OpenAL, " + what + ": " + std::to_string(o.sources) +
                                                       " sources playing (expected " +
                                                       std::to_string(voices) + ")");
                checks.expect(o.rmsDb[0] > -60.0 && o.rmsDb[1] > -60.0,
                              "OpenAL, " + what + ": both ears non-silent: " + fixed(o.rmsDb[0], 1) + " / " +
                                  fixed(o.rmsDb[1], 1) + " dBFS (expected > -60)");
            }
        }
    }
    report["rows"] = rows;

    // Direct against partitioned FFT convolution, 64 moving voices.
    const FftResult fft = benchFft(hrtf, 64, options.quick);
    const Timing direct = benchSegue(hrtf, 64, Motion::Moving, options.quick);
    std::printf("\n64 moving voices, %d taps: direct convolution %.2f ns/vframe, partitioned FFT (kissfft, "
                "%d-point, hop 128) %.2f ns/vframe (its output %.1f dB from the direct form's)\n",
                hrtf->filterFrames(), direct.nsPerVoiceFrame, fft.size, fft.nsPerVoiceFrame, fft.errorDb);
    report["direct_vs_fft"] = {{"voices", 64},
                               {"direct_ns_per_voice_frame", direct.nsPerVoiceFrame},
                               {"fft_ns_per_voice_frame", fft.nsPerVoiceFrame},
                               {"fft_points", fft.size},
                               {"fft_error_db", fft.errorDb}};
    checks.expect(fft.errorDb < -80.0, "the FFT form renders the same: " + fixed(fft.errorDb, 1) +
                                           " dB from the direct form (expected < -80)");

    // Accuracy.
    const double modelDb = modelErrorDb(hrtf, options.quick ? kRate / 10 : kRate / 2);
    const reference::RawSofa raw = reference::readRawSofa(options.sofa);
    const int stride = options.quick ? 24 : 4;
    const SofaAccuracy segueAccuracy = accuracyAgainstSofa(raw, stride, [&](const Vec3& d, auto& l, auto& r) {
        BinauralRenderer renderer;
        if (!renderer.prepare(hrtf)) return false;
        renderer.setTarget(d, 1.4, kGrid);
        std::vector<float> in(640, 0.0f), fl(640, 0.0f), fr(640, 0.0f);
        in[0] = 1.0f;
        renderer.render(in.data(), fl.data(), fr.data(), 640);
        l.assign(fl.begin(), fl.end());
        r.assign(fr.begin(), fr.end());
        return true;
    });
    SofaAccuracy alAccuracy;
    if (haveAl)
        alAccuracy = accuracyAgainstSofa(
            raw, stride, [&](const Vec3& d, auto& l, auto& r) { return al.impulseResponse(d, 640, l, r); });
    std::printf("\nAccuracy against the measured data (%d directions with |elevation| <= 40):\n",
                segueAccuracy.directions);
    std::printf("%-52s %10s %10s\n", "", "Segue", "OpenAL");
    const auto line = [&](const char* name, double a, double b, int decimals) {
        std::printf("%-52s %10s %10s\n", name, fixed(a, decimals).c_str(),
                    alAccuracy.ran ? fixed(b, decimals).c_str() : "-");
    };
    line("ITD error, mean (frames)", segueAccuracy.itdMeanFrames, alAccuracy.itdMeanFrames, 3);
    line("ITD error, max (frames)", segueAccuracy.itdMaxFrames, alAccuracy.itdMaxFrames, 3);
    line("ILD error, mean (dB)", segueAccuracy.ildMeanDb, alAccuracy.ildMeanDb, 3);
    line("ILD error, max (dB)", segueAccuracy.ildMaxDb, alAccuracy.ildMaxDb, 3);
    line("spectral error, RMS (dB, 1/3 octave, EQ removed)", segueAccuracy.spectralRmsDb,
         alAccuracy.spectralRmsDb, 3);
    line("spectral error, worst direction (dB)", segueAccuracy.spectralMaxDb, alAccuracy.spectralMaxDb, 3);
    std::printf("Segue against its own model in double precision: %.1f dB (error energy / signal energy)\n",
                modelDb);
    std::printf("OpenAL against its own model in double precision: not computed: its model (minimum-phase "
                "32-tap set, whole-frame delays, its own interpolation) is compared with the measured data, "
                "as Segue's is\n\n");
    report["accuracy"] = {{"segue_vs_double_model_db", modelDb},
                          {"segue_vs_sofa", accuracyJson(segueAccuracy)}};
    if (alAccuracy.ran) report["accuracy"]["openal_vs_sofa"] = accuracyJson(alAccuracy);

    checks.expect(modelDb < -100.0, "Segue renders its model: " + fixed(modelDb, 1) +
                                        " dB from the double-precision model (expected < -100)");
    checks.expect(segueAccuracy.ran && segueAccuracy.itdMaxFrames <= 1.0,
                  "Segue's ITD within one frame of the data's at every direction: worst " +
                      fixed(segueAccuracy.itdMaxFrames, 3) + " frames");
    if (haveAl)
        checks.expect(alAccuracy.ran && alAccuracy.itdAt90Frames > 20.0,
                      "OpenAL's HRTF is on: its ITD at 90 degrees is " + fixed(alAccuracy.itdAt90Frames, 2) +
                          " frames (expected > 20)");
    return report;
}

namespace {

struct BinauralArgs {
    std::string json;
    bool quick = false;
    bool noOpenAl = false;
    std::vector<int> voices{1, 64, 1024};
    int filterFrames = 128;
};

void addBenchBinauralCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<BinauralArgs>();
    CLI::App* cmd = bench.add_subcommand(
        "binaural", "Binaural (HRTF) voices: cost per voice-frame and accuracy, beside OpenAL Soft's HRTF");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_flag("--quick", args->quick, "Fewer frames, one run, fewer directions");
    cmd->add_flag("--no-openal", args->noOpenAl, "Do not run OpenAL Soft beside it");
    cmd->add_option("--voices", args->voices, "Voice counts (default 1 64 1024)")->check(CLI::Range(1, 4096));
    cmd->add_option("--filter-frames", args->filterFrames, "Taps of the HRIR filters (default 128)")
        ->check(CLI::Range(8, 512));
    cmd->callback([args, &exitCode] {
        BenchChecks checks("binaural");
        BinauralBenchOptions options;
        options.quick = args->quick;
        options.openal = !args->noOpenAl;
        options.voices = args->voices;
        options.filterFrames = args->filterFrames;
        nlohmann::json report = runBinauralBench(options, checks);
        report["checks"] = checks.json();
        if (!args->json.empty()) std::ofstream(args->json) << report.dump(2) << "\n";
        exitCode = checks.finish();
    });
}

const CommandRegistration kBenchBinauralRegistration{"bench", 50, addBenchBinauralCommand};

} // namespace

} // namespace segue::cli
