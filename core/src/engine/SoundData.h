#pragma once
// SoundData: a sound as the audio thread sees it. Immutable once published.
// In-memory sounds hold their decoded frames between guard regions of zeros, so the interpolators can
// read kMaxKernelExtent frames beyond either end without a bounds check. Streamed sounds hold no
// frames: their voices read from a StreamSlot filled by the loader thread.

#include "segue/core/Interpolation.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::detail {

constexpr int64_t kGuardFrames = kMaxKernelExtent + 2;

struct SoundData {
    std::string path;
    int sampleRate = 0;
    int channels = 0;
    int64_t frames = 0;
    bool streamed = false;
    float peak = 1.0f; // largest |sample| (1 for streamed sounds, whose frames are not all known)
    std::vector<float> storage; // (kGuardFrames + frames + kGuardFrames) * channels, in-memory only

    // [any] Frame 0 of the sound (in-memory only).
    const float* frameZero() const noexcept { return storage.data() + kGuardFrames * channels; }
};

} // namespace segue::detail
