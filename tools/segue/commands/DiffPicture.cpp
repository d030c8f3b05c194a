// The difference WAV and picture of DiffPicture.h.
#include "DiffPicture.h"

#include "PngWriter.h"
#include "TextRenderer.h"

#include <kiss_fftr.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <type_traits>
#include <vector>

namespace segue::cli {

const Rgb DiffPictureColours::kBackground{16, 16, 22};
const Rgb DiffPictureColours::kLevel{235, 80, 80};
const Rgb DiffPictureColours::kTolerance{255, 160, 0};
const Rgb DiffPictureColours::kMarker{255, 255, 0};
const Rgb DiffPictureColours::kGrid{54, 54, 66};

int DiffPictureLayout::levelRow(int channel, double db) const {
    const double clamped = std::clamp(db, kLevelFloorDb, 0.0);
    return levelTop(channel) + int(std::lround(-clamped));
}

int DiffPictureLayout::column(int64_t frame, int64_t frames) {
    if (frames <= 0) return kPlotLeft;
    return kPlotLeft + int(std::clamp<int64_t>(frame, 0, frames - 1) * kPlotWidth / frames);
}

namespace {

using Layout = DiffPictureLayout;
using Colours = DiffPictureColours;

constexpr int kFftSize = 256;
constexpr double kPi = 3.14159265358979323846;
constexpr Rgb kText{220, 220, 230};
constexpr Rgb kDimText{150, 150, 165};
constexpr Rgb kColourA{110, 200, 255};
constexpr Rgb kColourB{140, 240, 140};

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

// The frames pixel column x (0-based inside the plot) covers.
std::pair<int64_t, int64_t> columnFrames(int x, int64_t frames) {
    const int64_t begin = frames * x / Layout::kPlotWidth;
    const int64_t end = std::max(begin + 1, frames * (x + 1) / Layout::kPlotWidth);
    return {begin, std::min(end, frames)};
}

// Dark blue -> magenta -> orange -> pale yellow, for t in [0, 1].
Rgb heat(double t) {
    t = std::clamp(t, 0.0, 1.0);
    const double blue = t < 1.0 / 3.0 ? 0.3 + 1.5 * t
                                      : std::clamp(0.8 - 1.5 * (t - 1.0 / 3.0), 0.0, 1.0) +
                                            std::clamp(3.0 * (t - 0.8), 0.0, 1.0);
    return {uint8_t(std::lround(255.0 * std::clamp(1.5 * t, 0.0, 1.0))),
            uint8_t(std::lround(255.0 * std::clamp(1.5 * t - 0.5, 0.0, 1.0))),
            uint8_t(std::lround(255.0 * std::clamp(blue, 0.0, 1.0)))};
}

std::string formatted(const char* pattern, double value) {
    char text[64];
    std::snprintf(text, sizeof text, pattern, value);
    return text;
}

std::string dbText(double linear) {
    return linear > 0.0 ? formatted("%.1f dBFS", 20.0 * std::log10(linear)) : std::string("-inf dBFS");
}

class Painter {
public:
    Painter(const Layout& layout, int64_t frames, int sampleRate)
        : image(Layout::kWidth, layout.height(), Colours::kBackground), layout(layout), frames(frames),
          sampleRate(sampleRate), text(11) {}

    RgbImage image;
    const Layout& layout;
    int64_t frames;
    int sampleRate;
    TextRenderer text;

    void title(int bandTop, const std::string& label) {
        text.draw(image, Layout::kPlotLeft, bandTop - 5, label, kText);
    }

    void waves(const Signal& a, const Signal& b) {
        const int top = layout.waveTop();
        title(top, "A (blue) and B (green), every channel");
        double peak = 1e-9;
        for (const float x : a.samples)
            peak = std::max(peak, double(std::fabs(x)));
        for (const float x : b.samples)
            peak = std::max(peak, double(std::fabs(x)));
        const int mid = top + Layout::kWaveHeight / 2;
        image.fillRect(Layout::kPlotLeft, mid, Layout::kPlotWidth, 1, Colours::kGrid);
        text.draw(image, Layout::kPlotLeft - 6, top + 10, dbText(peak), kDimText, TextAlign::Right);
        const Signal* signals[2] = {&a, &b};
        const Rgb colours[2] = {kColourA, kColourB};
        for (int s = 0; s < 2; ++s) {
            for (int x = 0; x < Layout::kPlotWidth && frames > 0; ++x) {
                const auto [begin, end] = columnFrames(x, frames);
                float lo = 0.0f, hi = 0.0f;
                for (int64_t f = begin; f < end; ++f)
                    for (int c = 0; c < signals[s]->channels; ++c) {
                        lo = std::min(lo, signals[s]->at(f, c));
                        hi = std::max(hi, signals[s]->at(f, c));
                    }
                const double half = Layout::kWaveHeight / 2 - 1;
                const int y0 = mid - int(std::lround(std::clamp(hi / peak, -1.0, 1.0) * half));
                const int y1 = mid - int(std::lround(std::clamp(lo / peak, -1.0, 1.0) * half));
                for (int y = y0; y <= y1; ++y) {
                    if (s == 1 && image.at(Layout::kPlotLeft + x, y) == kColourA)
                        image.set(Layout::kPlotLeft + x, y, {200, 230, 220}); // both: pale
                    else
                        image.set(Layout::kPlotLeft + x, y, colours[s]);
                }
            }
        }
    }

    void level(int channel, const Signal& diff, double tolerance) {
        const int top = layout.levelTop(channel);
        title(top, "|B - A|, channel " + std::to_string(channel + 1) + ", dBFS (largest per column)");
        for (int db = 0; db >= int(Layout::kLevelFloorDb); db -= 20) {
            const int y = layout.levelRow(channel, db);
            image.fillRect(Layout::kPlotLeft, y, Layout::kPlotWidth, 1, Colours::kGrid);
            text.draw(image, Layout::kPlotLeft - 6, y + 4, std::to_string(db), kDimText, TextAlign::Right);
        }
        const int bottom = layout.levelRow(channel, Layout::kLevelFloorDb);
        for (int x = 0; x < Layout::kPlotWidth && frames > 0; ++x) {
            const auto [begin, end] = columnFrames(x, frames);
            float peak = 0.0f;
            for (int64_t f = begin; f < end; ++f)
                peak = std::max(peak, std::fabs(diff.at(f, channel)));
            if (peak <= 0.0f) continue;
            const int y0 = layout.levelRow(channel, 20.0 * std::log10(double(peak)));
            for (int y = y0; y <= bottom; ++y)
                image.set(Layout::kPlotLeft + x, y, Colours::kLevel);
        }
        if (tolerance > 0.0 && std::isfinite(tolerance)) {
            const double db = 20.0 * std::log10(tolerance);
            if (db >= Layout::kLevelFloorDb && db <= 0.0) {
                const int y = layout.levelRow(channel, db);
                image.fillRect(Layout::kPlotLeft, y, Layout::kPlotWidth, 1, Colours::kTolerance);
                text.draw(image, Layout::kPlotLeft + Layout::kPlotWidth + 4, y + 4, formatted("tol %.0f", db),
                          Colours::kTolerance);
            }
        }
    }

    void spectrum(int band, const Signal& s, const std::string& label) {
        const int top = layout.spectrumTop(band);
        title(top, label);
        std::unique_ptr<std::remove_pointer_t<kiss_fftr_cfg>, void (*)(void*)> cfg(
            kiss_fftr_alloc(kFftSize, 0, nullptr, nullptr), kiss_fftr_free);
        std::vector<float> window(kFftSize), input(kFftSize);
        std::vector<kiss_fft_cpx> bins(kFftSize / 2 + 1);
        for (int i = 0; i < kFftSize; ++i)
            window[size_t(i)] = float(0.5 - 0.5 * std::cos(2.0 * kPi * i / (kFftSize - 1)));
        const double windowSum = kFftSize * 0.5; // a full-scale sine's peak bin: amplitude * sum / 2
        for (int x = 0; x < Layout::kPlotWidth; ++x) {
            const int64_t centre = s.frames * (2 * int64_t(x) + 1) / (2 * int64_t(Layout::kPlotWidth));
            for (int i = 0; i < kFftSize; ++i)
                input[size_t(i)] = window[size_t(i)] * s.mono(centre - kFftSize / 2 + i);
            kiss_fftr(cfg.get(), input.data(), bins.data());
            for (int k = 0; k < Layout::kSpectrumHeight; ++k) {
                const double magnitude =
                    std::hypot(double(bins[size_t(k)].r), double(bins[size_t(k)].i)) / (windowSum / 2.0);
                const double db = magnitude > 1e-12 ? 20.0 * std::log10(magnitude) : -240.0;
                image.set(Layout::kPlotLeft + x, top + Layout::kSpectrumHeight - 1 - k,
                          heat((db + 120.0) / 120.0));
            }
        }
        // Frequency axis: 0, Nyquist / 2, Nyquist.
        const double nyquistKhz = sampleRate / 2000.0;
        const double marks[3] = {0.0, 0.5, 1.0};
        for (const double m : marks) {
            const int y =
                top + Layout::kSpectrumHeight - 1 - int(std::lround(m * (Layout::kSpectrumHeight - 1)));
            image.fillRect(Layout::kPlotLeft - 4, y, 4, 1, kDimText);
            text.draw(image, Layout::kPlotLeft - 6, y + 4, formatted("%.3g kHz", m * nyquistKhz), kDimText,
                      TextAlign::Right);
        }
        // The colour scale, -120 .. 0 dBFS.
        const int barLeft = Layout::kPlotLeft + Layout::kPlotWidth + 8;
        for (int y = 0; y < Layout::kSpectrumHeight; ++y)
            image.fillRect(barLeft, top + y, 10, 1, heat(1.0 - double(y) / (Layout::kSpectrumHeight - 1)));
        text.draw(image, barLeft + 13, top + 9, "0", kDimText);
        text.draw(image, barLeft + 13, top + Layout::kSpectrumHeight / 2 + 4, "-60", kDimText);
        text.draw(image, barLeft + 13, top + Layout::kSpectrumHeight, "-120", kDimText);
    }

    void marker(int64_t worstFrame) {
        if (worstFrame < 0) return;
        const int x = Layout::column(worstFrame, frames);
        const int top = layout.waveTop(), bottom = layout.levelTop(layout.channels) - Layout::kLabelHeight;
        // Solid over the waveforms; in the level bands only where nothing is drawn, so the bars stay.
        const int waveBottom = layout.waveTop() + Layout::kWaveHeight;
        for (int y = top; y < bottom; ++y)
            if (y < waveBottom || image.at(x, y) == Colours::kBackground || image.at(x, y) == Colours::kGrid)
                image.set(x, y, Colours::kMarker);
        text.draw(image, x + 3, top + 10, "worst: frame " + std::to_string(worstFrame), Colours::kMarker,
                  x > Layout::kPlotLeft + Layout::kPlotWidth - 140 ? TextAlign::Right : TextAlign::Left);
    }

    void timeAxis() {
        const int y = image.height - Layout::kAxisHeight;
        image.fillRect(Layout::kPlotLeft, y + 2, Layout::kPlotWidth, 1, kDimText);
        const double seconds = double(frames) / sampleRate;
        double step = 1e-4;
        for (const double s : {1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 0.01, 0.02,  0.05,  0.1,   0.2,    0.5,
                               1.0,  2.0,  5.0,  10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1200.0, 3600.0})
            if (seconds / s <= 10.0) {
                step = s;
                break;
            }
        for (int k = 0; k * step <= seconds + 1e-12 && frames > 0; ++k) {
            const int x = Layout::kPlotLeft +
                          int(std::lround(k * step * sampleRate * Layout::kPlotWidth / double(frames)));
            if (x >= Layout::kPlotLeft + Layout::kPlotWidth) break;
            image.fillRect(x, y + 2, 1, 5, kDimText);
            text.draw(image, x, y + 18, formatted("%g", k * step), kDimText, TextAlign::Centre);
        }
        text.draw(image, Layout::kPlotLeft + Layout::kPlotWidth, y + 18, "s", kDimText, TextAlign::Left);
    }
};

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

Result<void> writeDifferencePicture(const std::string& path, const DecodedAudio& a, const DecodedAudio& b,
                                    const DiffPictureInfo& info) {
    const int channels = std::max(a.info.channels, b.info.channels);
    const int64_t frames = differenceFrames(a, b);
    const Signal sa = resized(a, frames, channels);
    const Signal sb = resized(b, frames, channels);
    Signal diff = sb;
    int64_t worstFrame = -1;
    float worst = 0.0f;
    for (size_t i = 0; i < diff.samples.size(); ++i) {
        diff.samples[i] = sb.samples[i] - sa.samples[i];
        if (std::fabs(diff.samples[i]) > worst) {
            worst = std::fabs(diff.samples[i]);
            worstFrame = int64_t(i) / channels;
        }
    }
    const Layout layout{.channels = channels};
    Painter painter(layout, frames, a.info.sampleRate);
    TextRenderer& text = painter.text;
    text.draw(painter.image, 10, 17, "A  " + info.nameA, kColourA);
    text.draw(painter.image, 10, 35, "B  " + info.nameB, kColourB);
    std::string summary = "max |B - A| " + dbText(worst);
    if (worstFrame >= 0)
        summary += " at frame " + std::to_string(worstFrame) +
                   formatted(" (%.3f s)", double(worstFrame) / a.info.sampleRate);
    text.draw(painter.image, Layout::kWidth - 10, 17, summary, kText, TextAlign::Right);
    const std::string tolerance = info.maxAbsTolerance == 0.0 ? std::string("tolerance: bit-identical")
                                  : std::isfinite(info.maxAbsTolerance)
                                      ? "tolerance " + dbText(info.maxAbsTolerance) + " (orange)"
                                      : std::string("no max-abs tolerance");
    text.draw(painter.image, Layout::kWidth - 10, 35, tolerance, Colours::kTolerance, TextAlign::Right);

    painter.waves(sa, sb);
    for (int c = 0; c < channels; ++c)
        painter.level(c, diff, info.maxAbsTolerance);
    painter.spectrum(0, sa, "A: spectrogram of the mono mix");
    painter.spectrum(1, sb, "B: spectrogram of the mono mix");
    painter.spectrum(2, diff, "B - A: spectrogram of the mono mix");
    painter.marker(worstFrame);
    painter.timeAxis();
    return writePng(path, painter.image);
}

} // namespace segue::cli
