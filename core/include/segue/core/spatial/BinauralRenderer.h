#pragma once
// BinauralRenderer: one mono source rendered for headphones through an Hrtf (docs/spatial.md, "Binaural").
// One renderer per 3D voice; every renderer shares one immutable Hrtf.
//
// Per ear, the output is the input delayed by a whole number of frames and convolved (direct form,
// filterFrames taps) with the Hrtf's interpolated onset-aligned filter, which carries the fractional
// part of the delay (Hrtf.h: 16 phases, the ITD to 1/32 frame). The direction and distance change only
// where setTarget() is called (the engine's grid points); then both ears crossfade linearly from the old
// filters and delays to the new ones over fadeFrames (the grid segment), so a moving source does not
// click and its ITD moves without a jump. Renders are the same at any block size: the crossfade is
// counted in frames, and a target given during a crossfade starts when that crossfade ends.
//
// Near field: the data set is measured at one distance R (MIT KEMAR: 1.4 m). For a source closer than R
// each ear gets the level change of a point source between the head's centre and that ear:
//   g_ear(r) = (r / r_ear(r)) / (R / r_ear(R)),
// r_ear the distance from the source to the ear (ears at +-headRadiusMetres on the interaural axis),
// so the ear facing the source gets louder and the other quieter (an ILD boost: +3.2 dB / -0.5 dB at
// 0.25 m to the side, head radius 8.75 cm); distances below nearFieldMinMetres are clamped to it. At R
// and beyond the gains are 1 (the data set as measured). Distance attenuation is not the renderer's: the
// engine applies it to the voice as for every 3D voice.
//
// Threads: prepare() on [control] (allocates); reset(), setTarget() and render() on [audio]: noexcept, no
// allocation, no lock. A renderer is destroyed on [control] (it may hold the last reference to its Hrtf).
//
// Ownership: immutable after prepare: the Hrtf, the config, the buffer sizes. Audio thread only:
// everything else (history, filter sets, crossfade state).

#include "segue/core/Error.h"
#include "segue/core/spatial/Hrtf.h"
#include "segue/core/spatial/Vec3.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace segue::spatial {

struct BinauralConfig {
    double headRadiusMetres = 0.0875; // the ears' distance from the head's centre (near field)
    double nearFieldMinMetres = 0.15; // closer sources are rendered at this distance
};

// [any] The near-field gains of each ear for a source in `direction` (listener frame) at `distanceMetres`,
// for a data set measured at `measuredMetres` (1, 1 at and beyond it).
void nearFieldGains(const Vec3& direction, double distanceMetres, double measuredMetres,
                    const BinauralConfig& config, double& leftGain, double& rightGain) noexcept;

class BinauralRenderer {
public:
    BinauralRenderer() = default;
    BinauralRenderer(const BinauralRenderer&) = delete;
    BinauralRenderer& operator=(const BinauralRenderer&) = delete;
    BinauralRenderer(BinauralRenderer&&) noexcept = default;
    BinauralRenderer& operator=(BinauralRenderer&&) noexcept = default;

    // [control] Allocates the history and the filter sets for `hrtf` (not null), then reset().
    Result<void> prepare(std::shared_ptr<const Hrtf> hrtf, const BinauralConfig& config = {});
    bool prepared() const noexcept { return m_hrtf != nullptr; }
    const Hrtf* hrtf() const noexcept { return m_hrtf.get(); }

    // [audio] Clears the history (silence) and the crossfade; the next setTarget() applies at once.
    void reset() noexcept;

    // [audio] From the next frame render() renders, the source is in `direction` (listener frame, any
    // length; a zero vector is straight ahead) at `distanceMetres`. The filters crossfade from the current
    // ones over fadeFrames (>= 1) frames; the first target after prepare() or reset() applies at once (no
    // fade from nothing). During a crossfade the target waits for it to end (the latest one wins).
    void setTarget(const Vec3& direction, double distanceMetres, int64_t fadeFrames) noexcept;

    // [audio] Renders `frames` frames of `mono` and adds them into `left` and `right`.
    void render(const float* mono, float* left, float* right, int frames) noexcept;

    // [any] The target being rendered (the new one during a crossfade): its delays and ITD in frames
    // (Hrtf::Pair::itdFrames: positive when the left ear hears the source first).
    double delayFrames(Ear ear) const noexcept {
        return m_sets[m_fading ? 1 - m_current : m_current].delay[int(ear)];
    }
    double itdFrames() const noexcept { return delayFrames(Ear::Right) - delayFrames(Ear::Left); }
    bool fading() const noexcept { return m_fading; }

private:
    struct FilterSet {
        std::vector<float> reversed[2]; // taps in reverse order, per ear
        int wholeDelay[2] = {0, 0};
        double delay[2] = {0.0, 0.0};
    };
    struct Target {
        Vec3 direction;
        double distanceMetres = 0.0;
        int64_t fadeFrames = 1;
    };

    void computeSet(FilterSet& set, const Target& target) noexcept;
    void startTarget(const Target& target) noexcept;
    void renderChunk(int frames, float* left, float* right) noexcept;

    // Immutable after prepare.
    std::shared_ptr<const Hrtf> m_hrtf;
    BinauralConfig m_config;
    int m_taps = 0;
    int m_capacity = 0; // history ring: a power of two, held twice (mirrored) so windows are contiguous

    // Audio thread only.
    std::vector<float> m_ring;    // 2 x m_capacity
    std::vector<float> m_scratch; // filterFrames taps
    int m_write = 0;              // ring index of the next input frame
    FilterSet m_sets[2];
    int m_current = 0;
    bool m_fading = false;
    bool m_snap = true; // the next target applies at once
    int64_t m_fadePosition = 0, m_fadeFrames = 1;
    bool m_pending = false;
    Target m_pendingTarget;
};

} // namespace segue::spatial
