#pragma once
// Downmix: a render in one output layout folded into a layout with fewer channels (stereo or mono), by
// the coefficients of ITU-R BS.775 (Table 2), k = 0.7071 (1/sqrt(2), -3 dB):
//   5.1 (3/2) to stereo:   L' = L + k C + k Ls              R' = R + k C + k Rs
//   5.1 (3/2) to mono:     M  = k L + k R + C + 0.5 Ls + 0.5 Rs
//   quad (2/2) to stereo:  L' = FL + k BL                   R' = FR + k BR
//   quad (2/2) to mono:    M  = k FL + k FR + 0.5 BL + 0.5 BR
//   stereo to mono:        M  = k L + k R
//   7.1 (3/4): BS.775 stops at 3/2 (two surround channels); the back and the side pair are both
//   surrounds, so each gets the surround coefficient (L' = L + k C + k Ls + k Lb; M = k L + k R + C + 0.5
//   of each).
//   A layout to itself is the identity.
// The LFE is dropped (BS.775 leaves it out of the downmix) unless DownmixOptions::lfeGainLinear is above 0,
// which adds it to every output channel at that gain. Nothing is normalised: a downmix can exceed full scale
// (L' reaches 2.41 when L, C and Ls are all at full scale), as the standard's coefficients do.
//
// Threads: [any]. applyDownmix is noexcept and allocates nothing (it may run on the audio thread).

#include "segue/core/Error.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <array>
#include <cstdint>

namespace segue::spatial {

struct DownmixOptions {
    double lfeGainLinear = 0.0; // 0: the LFE is dropped
};

struct DownmixMatrix {
    Layout from = Layout::Stereo, to = Layout::Stereo;
    int inputChannels = 2, outputChannels = 2;
    // gains[output][input]: output channel o = sum over i of gains[o][i] x input channel i.
    std::array<std::array<double, kMaxSpeakers>, kMaxSpeakers> gains{};
};

// [any] The matrix from `from` to `to`: an InvalidArgument error unless `to` is mono or stereo with at most
// as many channels as `from` (no upmix), or the lfe gain is not finite and >= 0.
Result<DownmixMatrix> downmixMatrix(Layout from, Layout to, const DownmixOptions& options = {});

// [any] Folds `frames` interleaved frames of matrix.inputChannels into matrix.outputChannels (interleaved);
// `in` and `out` must not overlap. Each output sample is accumulated in double and rounded to float once.
void applyDownmix(const DownmixMatrix& matrix, const float* in, int64_t frames, float* out) noexcept;

} // namespace segue::spatial
