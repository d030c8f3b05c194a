#include "segue/core/spatial/Downmix.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

namespace segue::spatial {

namespace {

// What a channel is to BS.775: front left and right, centre, LFE, or a surround on either side.
enum class Role : uint8_t { FrontLeft, FrontRight, Centre, Lfe, SurroundLeft, SurroundRight };

Role roleOf(const SpeakerLayout& layout, int channel) noexcept {
    if (channel == layout.lfeChannel) return Role::Lfe;
    const char* name = layout.names[size_t(channel)];
    if (layout.layout == Layout::Mono || std::strcmp(name, "C") == 0) return Role::Centre;
    if (channel == 0) return Role::FrontLeft; // L, FL
    if (channel == 1) return Role::FrontRight;
    // Every other speaker is a surround: on the left at a positive azimuth (Ls, Lb, BL).
    return layout.azimuthsDeg[size_t(channel)] > 0.0 ? Role::SurroundLeft : Role::SurroundRight;
}

// BS.775's gains of a channel of each role: into L', into R' and into M.
struct RoleGains {
    double left, right, mono;
};

RoleGains gainsOf(Role role, double lfeGain) noexcept {
    constexpr double k = std::numbers::sqrt2 / 2.0; // 0.7071, -3 dB
    switch (role) {
    case Role::FrontLeft:
        return {1.0, 0.0, k};
    case Role::FrontRight:
        return {0.0, 1.0, k};
    case Role::Centre:
        return {k, k, 1.0};
    case Role::SurroundLeft:
        return {k, 0.0, 0.5};
    case Role::SurroundRight:
        return {0.0, k, 0.5};
    case Role::Lfe:
        return {lfeGain, lfeGain, lfeGain};
    }
    return {0.0, 0.0, 0.0};
}

} // namespace

Result<DownmixMatrix> downmixMatrix(Layout from, Layout to, const DownmixOptions& options) {
    const SpeakerLayout& in = speakerLayout(from);
    const SpeakerLayout& out = speakerLayout(to);
    if (to != Layout::Mono && to != Layout::Stereo)
        return makeError(ErrorCode::InvalidArgument, std::string("downmix from ") + toString(from) + " to " +
                                                         toString(to) +
                                                         ": expected mono or stereo as the target");
    if (out.channels > in.channels)
        return makeError(ErrorCode::InvalidArgument,
                         std::string("downmix from ") + toString(from) + " to " + toString(to) +
                             ": expected a target with at most the source's " + std::to_string(in.channels) +
                             " channels (a downmix, not an upmix)");
    if (!(options.lfeGainLinear >= 0.0) || !std::isfinite(options.lfeGainLinear))
        return makeError(ErrorCode::InvalidArgument,
                         "downmix: LFE gain: expected a finite linear gain >= 0, found " +
                             std::to_string(options.lfeGainLinear));
    DownmixMatrix m;
    m.from = from;
    m.to = to;
    m.inputChannels = in.channels;
    m.outputChannels = out.channels;
    for (int i = 0; i < in.channels; ++i) { // a layout to itself comes out as the identity
        const RoleGains g = gainsOf(roleOf(in, i), options.lfeGainLinear);
        if (to == Layout::Stereo) {
            m.gains[0][size_t(i)] = g.left;
            m.gains[1][size_t(i)] = g.right;
        } else {
            m.gains[0][size_t(i)] = g.mono;
        }
    }
    return m;
}

void applyDownmix(const DownmixMatrix& matrix, const float* in, int64_t frames, float* out) noexcept {
    const int inputs = matrix.inputChannels, outputs = matrix.outputChannels;
    for (int64_t f = 0; f < frames; ++f) {
        const float* x = in + f * inputs;
        float* y = out + f * outputs;
        for (int o = 0; o < outputs; ++o) {
            const auto& row = matrix.gains[size_t(o)];
            double sum = 0.0;
            for (int i = 0; i < inputs; ++i)
                sum += row[size_t(i)] * double(x[i]);
            y[o] = float(sum);
        }
    }
}

} // namespace segue::spatial
