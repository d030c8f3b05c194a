#include "dsp/SignalAnalysis.h"

#include "dsp/SincTable.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segue::dsp {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// cos and sin of 2 pi f n, with the phase reduced exactly enough for long runs.
inline void unitPhasor(double cyclesPerFrame, int64_t n, double& c, double& s) {
    const double cycles = cyclesPerFrame * double(n);
    const double angle = kTwoPi * (cycles - std::floor(cycles));
    c = std::cos(angle);
    s = std::sin(angle);
}

} // namespace

SineFit fitSine(const float* x, int64_t frames, double cyclesPerFrame, int stride) noexcept {
    SineFit fit;
    if (frames <= 0) return fit;
    // Normal equations of x ~ a cos + b sin.
    double cc = 0, ss = 0, cs = 0, xc = 0, xs = 0;
    for (int64_t n = 0; n < frames; ++n) {
        double c, s;
        unitPhasor(cyclesPerFrame, n, c, s);
        const double v = x[n * stride];
        cc += c * c;
        ss += s * s;
        cs += c * s;
        xc += v * c;
        xs += v * s;
    }
    const double det = cc * ss - cs * cs;
    if (!(std::abs(det) > 0.0)) return fit;
    const double a = (xc * ss - xs * cs) / det;
    const double b = (xs * cc - xc * cs) / det;
    double residual = 0.0;
    for (int64_t n = 0; n < frames; ++n) {
        double c, s;
        unitPhasor(cyclesPerFrame, n, c, s);
        const double e = double(x[n * stride]) - (a * c + b * s);
        residual += e * e;
    }
    fit.amplitude = std::hypot(a, b);
    fit.phaseRadians = std::atan2(-b, a);
    fit.signalPower = 0.5 * fit.amplitude * fit.amplitude;
    fit.residualPower = residual / double(frames);
    fit.sinadDb = fit.residualPower > 0.0 ? 10.0 * std::log10(fit.signalPower / fit.residualPower) : 300.0;
    return fit;
}

double estimateFrequency(const float* x, int64_t frames, double approx, int64_t segmentFrames,
                         int stride) noexcept {
    const int64_t segments = segmentFrames > 0 ? frames / segmentFrames : 0;
    if (segments < 2) return approx;
    double f = approx;
    for (int pass = 0; pass < 2; ++pass) {
        // Segment k fits x[start + m] ~ A cos(2 pi f m + phi_k). With the true frequency f + df,
        // phi_k - 2 pi f start = 2 pi df start + const: unwrap it and regress it on the segment start.
        double sumT = 0, sumP = 0, sumTT = 0, sumTP = 0, previous = 0;
        for (int64_t k = 0; k < segments; ++k) {
            const int64_t start = k * segmentFrames;
            const SineFit fit = fitSine(x + start * stride, segmentFrames, f, stride);
            const double cycles = f * double(start);
            double phase = fit.phaseRadians - kTwoPi * (cycles - std::floor(cycles));
            if (k > 0) phase = previous + std::remainder(phase - previous, kTwoPi);
            previous = phase;
            const double t = double(start);
            sumT += t;
            sumP += phase;
            sumTT += t * t;
            sumTP += t * phase;
        }
        const double m = double(segments);
        const double slope = (m * sumTP - sumT * sumP) / (m * sumTT - sumT * sumT); // radians per frame
        f += slope / kTwoPi;
    }
    return f;
}

ToneRender renderTone(const ToneSetup& setup) {
    ToneRender render;
    const double ratio = setup.pitch * setup.sourceRate / setup.outputRate;
    render.step = std::min(stepFromRatio(ratio), kMaxStep);
    const double exactRatio = ratioFromStep(render.step);
    const double sourceCyclesPerFrame = setup.toneHz / setup.sourceRate;
    render.outputCyclesPerFrame = sourceCyclesPerFrame * exactRatio;

    const KernelExtent extent = kernelExtent(setup.tier, render.step);
    const int64_t guard = std::max(extent.before, extent.after) + 8;
    const int64_t sourceFrames = int64_t(std::ceil(double(setup.outputFrames) * exactRatio)) + 2 * guard + 8;
    const int channels = setup.channels == 2 ? 2 : 1;
    std::vector<float> source(size_t(sourceFrames * channels));
    for (int64_t i = 0; i < sourceFrames; ++i) {
        double c, s;
        unitPhasor(sourceCyclesPerFrame, i - guard, c, s);
        const float v = float(setup.amplitude * s);
        for (int ch = 0; ch < channels; ++ch)
            source[size_t(i * channels + ch)] = v;
    }

    render.left.assign(size_t(setup.outputFrames), 0.0f);
    if (channels == 2) render.right.assign(size_t(setup.outputFrames), 0.0f);
    SourcePosition pos{guard, setup.startFrac};
    const int block = std::max(1, setup.blockFrames);
    for (int64_t done = 0; done < setup.outputFrames;) {
        const int n = int(std::min<int64_t>(block, setup.outputFrames - done));
        resample(setup.tier, source.data(), channels, pos, render.step, render.left.data() + done,
                 channels == 2 ? render.right.data() + done : nullptr, n);
        done += n;
    }
    return render;
}

ToneQuality measureToneQuality(const ToneSetup& setup) {
    const ToneRender render = renderTone(setup);
    const int64_t frames = int64_t(render.left.size());
    const SineFit fit = fitSine(render.left.data(), frames, render.outputCyclesPerFrame);
    ToneQuality quality;
    quality.sinadDb = fit.sinadDb;
    quality.gainDb = 20.0 * std::log10(std::max(fit.amplitude, 1e-300) / setup.amplitude);
    // Output frame n plays source position startFrac + n * step (32.32) past the tone's phase origin.
    const double sourceCyclesPerFrame = setup.toneHz / setup.sourceRate;
    double error = 0.0;
    for (int64_t n = 0; n < frames; ++n) {
        const uint64_t acc = uint64_t(setup.startFrac) + uint64_t(n) * render.step;
        const double whole = sourceCyclesPerFrame * double(acc >> 32);
        const double part = sourceCyclesPerFrame * (double(uint32_t(acc)) / double(kFixedOne));
        const double cycles = (whole - std::floor(whole)) + part;
        const double ideal = setup.amplitude * std::sin(kTwoPi * (cycles - std::floor(cycles)));
        const double e = double(render.left[size_t(n)]) - ideal;
        error += e * e;
    }
    error /= double(std::max<int64_t>(1, frames));
    const double reference = 0.5 * setup.amplitude * setup.amplitude;
    quality.strictSinadDb = error > 0.0 ? 10.0 * std::log10(reference / error) : 300.0;
    return quality;
}

double measureSinadDb(const ToneSetup& setup) {
    return measureToneQuality(setup).sinadDb;
}

AliasRejection measureAliasRejection(const ToneSetup& setup) {
    const ToneRender render = renderTone(setup);
    AliasRejection result;
    const double f = render.outputCyclesPerFrame;
    result.foldedCyclesPerFrame = std::abs(f - std::round(f));
    const int64_t n = int64_t(render.left.size());
    const SineFit image = fitSine(render.left.data(), n, result.foldedCyclesPerFrame);
    const double reference = setup.amplitude;
    result.imageDb = image.amplitude > 0.0 ? 20.0 * std::log10(reference / image.amplitude) : 300.0;
    double power = 0.0;
    for (float v : render.left)
        power += double(v) * double(v);
    power /= double(std::max<int64_t>(1, n));
    result.totalDb = power > 0.0 ? 10.0 * std::log10(0.5 * reference * reference / power) : 300.0;
    return result;
}

double measurePitchErrorCents(const ToneSetup& setup) {
    const ToneRender render = renderTone(setup);
    const double intended = setup.toneHz * setup.pitch / setup.outputRate;
    const double measured =
        estimateFrequency(render.left.data(), int64_t(render.left.size()), render.outputCyclesPerFrame);
    return 1200.0 * std::log2(measured / intended);
}

} // namespace segue::dsp
