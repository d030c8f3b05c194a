// The difference WAV and picture of DiffPicture.h.
#include "DiffPicture.h"

#include "PngWriter.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

namespace segue::cli {

namespace {

constexpr int kFftSize = 256;
constexpr double kPi = 3.14159265358979323846;

// Sample (frame, channel) of `audio`, 0 outside it.
float sampleAt(const DecodedAudio& audio, int64_t frame, int channel) {
    const int channels = audio.info.channels;
    if (frame < 0 || frame >= audio.info.frames || channel >= channels) return 0.0f;
    return audio.samples[size_t(frame) * size_t(channels) + size_t(channel)];
}

// One signal of the picture, as interleaved samples.
struct Signal {
    std::vector<float> samples;
    int channels = 1;
    int64_t frames = 0;
    float at(int64_t frame, int channel) const {
        return samples[size_t(frame) * size_t(channels) + size_t(channel)];
    }
    float mono(int64_t frame) const {
        if (frame < 0 || frame >= frames) return 0.0f;
        float sum = 0.0f;
        for (int c = 0; c < channels; ++c)
            sum += at(frame, c);
        return sum / float(channels);
    }
};

Signal resized(const DecodedAudio& audio, int64_t frames, int channels) {
    Signal s;
    s.channels = channels;
    s.frames = frames;
    s.samples.resize(size_t(frames) * size_t(channels));
    for (int64_t f = 0; f < frames; ++f)
        for (int c = 0; c < channels; ++c)
            s.samples[size_t(f) * size_t(channels) + size_t(c)] = sampleAt(audio, f, c);
    return s;
}

void fft(std::vector<std::complex<double>>& x) { // iterative radix-2, in place, size a power of two
    const size_t n = x.size();
    for (size_t i = 1, j = 0; i < n; ++i) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1)
            j ^= bit;
        j ^= bit;
        if (i < j) std::swap(x[i], x[j]);
    }
    for (size_t len = 2; len <= n; len <<= 1) {
        const double angle = -2.0 * kPi / double(len);
        const std::complex<double> step(std::cos(angle), std::sin(angle));
        for (size_t i = 0; i < n; i += len) {
            std::complex<double> w(1.0);
            for (size_t k = 0; k < len / 2; ++k) {
                const std::complex<double> u = x[i + k], v = x[i + k + len / 2] * w;
                x[i + k] = u + v;
                x[i + k + len / 2] = u - v;
                w *= step;
            }
        }
    }
}

// Dark blue -> magenta -> orange -> pale yellow, for t in [0, 1].
void heat(double t, uint8_t& r, uint8_t& g, uint8_t& b) {
    t = std::clamp(t, 0.0, 1.0);
    const double blue = t < 1.0 / 3.0 ? 0.3 + 1.5 * t
                                      : std::clamp(0.8 - 1.5 * (t - 1.0 / 3.0), 0.0, 1.0) +
                                            std::clamp(3.0 * (t - 0.8), 0.0, 1.0);
    r = uint8_t(std::lround(255.0 * std::clamp(1.5 * t, 0.0, 1.0)));
    g = uint8_t(std::lround(255.0 * std::clamp(1.5 * t - 0.5, 0.0, 1.0)));
    b = uint8_t(std::lround(255.0 * std::clamp(blue, 0.0, 1.0)));
}

void drawWave(RgbImage& image, int top, const Signal& s, double scale, uint8_t r, uint8_t g, uint8_t b) {
    const int width = image.width;
    const int mid = top + kDiffWaveHeight / 2;
    for (int x = 0; x < width; ++x)
        image.set(x, mid, 60, 60, 70);
    if (s.frames == 0 || scale <= 0.0) return;
    for (int x = 0; x < width; ++x) {
        const int64_t begin = s.frames * x / width;
        const int64_t end = std::max(begin + 1, s.frames * (x + 1) / width);
        float lo = 0.0f, hi = 0.0f;
        for (int64_t f = begin; f < end && f < s.frames; ++f)
            for (int c = 0; c < s.channels; ++c) {
                lo = std::min(lo, s.at(f, c));
                hi = std::max(hi, s.at(f, c));
            }
        const double half = kDiffWaveHeight / 2 - 1;
        const int y0 = mid - int(std::lround(std::clamp(hi / scale, -1.0, 1.0) * half));
        const int y1 = mid - int(std::lround(std::clamp(lo / scale, -1.0, 1.0) * half));
        for (int y = y0; y <= y1; ++y)
            image.set(x, y, r, g, b);
    }
}

void drawSpectrum(RgbImage& image, int top, const Signal& s) {
    std::vector<double> window(kFftSize);
    for (int i = 0; i < kFftSize; ++i)
        window[size_t(i)] = 0.5 - 0.5 * std::cos(2.0 * kPi * i / (kFftSize - 1));
    const double windowSum = kFftSize * 0.5; // a full-scale sine's peak bin: amplitude * sum / 2
    std::vector<std::complex<double>> bins(kFftSize);
    for (int x = 0; x < image.width; ++x) {
        const int64_t centre = s.frames * (2 * int64_t(x) + 1) / (2 * int64_t(image.width));
        for (int i = 0; i < kFftSize; ++i)
            bins[size_t(i)] = window[size_t(i)] * double(s.mono(centre - kFftSize / 2 + i));
        fft(bins);
        for (int k = 0; k < kDiffSpectrumHeight; ++k) {
            const double magnitude = std::abs(bins[size_t(k)]) / (windowSum / 2.0);
            const double db = magnitude > 1e-12 ? 20.0 * std::log10(magnitude) : -240.0;
            uint8_t r, g, b;
            heat((db + 120.0) / 120.0, r, g, b);
            image.set(x, top + kDiffSpectrumHeight - 1 - k, r, g, b);
        }
    }
}

} // namespace

int64_t differenceFrames(const DecodedAudio& a, const DecodedAudio& b) {
    return std::max(a.info.frames, b.info.frames);
}

Result<void> writeDifferenceWav(const std::string& path, const DecodedAudio& a, const DecodedAudio& b) {
    const int channels = a.info.channels;
    const int64_t frames = differenceFrames(a, b);
    AudioWriterConfig config;
    config.format = FileFormat::Wav;
    config.sampleFormat = SampleFormat::Float32;
    config.sampleRate = a.info.sampleRate;
    config.channels = channels;
    auto writer = AudioFileWriter::create(path, config);
    if (!writer) return std::move(writer).error();
    std::vector<float> block;
    constexpr int64_t kBlock = 4096;
    for (int64_t start = 0; start < frames; start += kBlock) {
        const int64_t n = std::min(kBlock, frames - start);
        block.resize(size_t(n) * size_t(channels));
        for (int64_t f = 0; f < n; ++f)
            for (int c = 0; c < channels; ++c)
                block[size_t(f) * size_t(channels) + size_t(c)] =
                    sampleAt(b, start + f, c) - sampleAt(a, start + f, c);
        if (auto ok = (*writer)->write(block.data(), n); !ok) return ok;
    }
    return (*writer)->close();
}

Result<void> writeDifferencePicture(const std::string& path, const DecodedAudio& a, const DecodedAudio& b) {
    const int channels = std::max(a.info.channels, b.info.channels);
    const int64_t frames = differenceFrames(a, b);
    Signal sa = resized(a, frames, channels);
    Signal sb = resized(b, frames, channels);
    Signal diff = sb;
    for (size_t i = 0; i < diff.samples.size(); ++i)
        diff.samples[i] = sb.samples[i] - sa.samples[i];
    auto peakOf = [](const Signal& s) {
        float peak = 0.0f;
        for (float x : s.samples)
            peak = std::max(peak, std::fabs(x));
        return double(peak);
    };
    const double shared = std::max({peakOf(sa), peakOf(sb), 1e-9});
    const double diffPeak = std::max(peakOf(diff), 1e-12);

    RgbImage image(kDiffPictureWidth, kDiffPictureHeight, 16, 16, 22);
    const Signal* signals[3] = {&sa, &sb, &diff};
    const uint8_t colours[3][3] = {{110, 200, 255}, {140, 240, 140}, {255, 90, 90}};
    for (int band = 0; band < 3; ++band) {
        const int top = band * (kDiffWaveHeight + kDiffSpectrumHeight + kDiffBandGap);
        drawWave(image, top, *signals[band], band == 2 ? diffPeak : shared, colours[band][0],
                 colours[band][1], colours[band][2]);
        drawSpectrum(image, top + kDiffWaveHeight, *signals[band]);
        if (band < 2)
            for (int y = 0; y < kDiffBandGap; ++y)
                for (int x = 0; x < image.width; ++x)
                    image.set(x, top + kDiffWaveHeight + kDiffSpectrumHeight + y, 200, 200, 200);
    }
    return writePng(path, image);
}

} // namespace segue::cli
