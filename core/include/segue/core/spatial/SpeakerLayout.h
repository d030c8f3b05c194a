#pragma once
// Output layouts and speaker panning. Channels are in SMPTE / WAVE_FORMAT_EXTENSIBLE order, each layout
// with its WAV channel mask:
//   mono    C                           0x4
//   stereo  L R                         0x3      L +30, R -30 degrees
//   quad    FL FR BL BR                 0x33     +-45, +-135
//   5.1     L R C LFE Ls Rs             0x60F    +-30, 0, LFE, +-110 (ITU-R BS.775)
//   7.1     L R C LFE Lb Rb Ls Rs       0x63F    +-30, 0, LFE, +-150 (back), +-90 (side)
// Azimuths are positive to the left (Vec3.h). Panning is pairwise amplitude panning (2D VBAP, Pulkki
// 1997) between the two speakers around the source, normalised so the squares of the gains sum to 1
// (constant power); the LFE gets nothing. Stereo cannot place a source behind: an azimuth behind is
// mirrored to the front (a source at 150 degrees sounds where one at 30 would), and one beyond a speaker
// sounds from that speaker alone. Spread s in 0..1 blends
// the point-source gains with an even spread over every speaker, keeping the power at 1:
// g_i = sqrt((1 - s) v_i^2 + s / N).

#include "segue/core/Error.h"

#include <array>
#include <cstdint>
#include <string>

namespace segue::spatial {

enum class Layout : uint8_t { Mono, Stereo, Quad, Surround51, Surround71 };

constexpr int kMaxSpeakers = 8;

struct SpeakerLayout {
    Layout layout;
    int channels;
    uint32_t wavChannelMask;
    int lfeChannel;                               // -1 when there is none
    std::array<double, kMaxSpeakers> azimuthsDeg; // by channel (the LFE's is unused)
    std::array<const char*, kMaxSpeakers> names;  // "L", "R", "C", "LFE", ...
};

// [any] The description of a layout.
const SpeakerLayout& speakerLayout(Layout layout) noexcept;
// [any] Stable names ("mono", "stereo", "quad", "5.1", "7.1") and their inverse.
const char* toString(Layout layout) noexcept;
bool parseLayout(const std::string& name, Layout& out) noexcept;

// [any] The gains of a point source at `azimuthRad` with spread `spread` (0..1, clamped), one per channel
// of the layout, into gains[0, channels). The squares of the gains sum to 1 (the LFE's is 0).
void panGains(const SpeakerLayout& layout, double azimuthRad, double spread, float* gains) noexcept;
// The same in double precision (the reference of `segue bench spatial` and of the tests).
void panGainsDouble(const SpeakerLayout& layout, double azimuthRad, double spread, double* gains) noexcept;

} // namespace segue::spatial
