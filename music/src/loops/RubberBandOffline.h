#pragma once
// RubberBandOffline: one offline Rubber Band 3.1.2 pass over a block of interleaved audio, with the
// library's known bugs worked around (private to segue_music; tests pin the bugs through the switches).
//
//   - R3 does not flush on process(nullptr, 0, true): about 5,000 tail frames are lost. The last real
//     block is passed with final = true instead (FinalBlock::WithLastBlock).
//   - A block larger than setMaxProcessSize corrupts the output: blocks are never larger than
//     maxProcessFrames (BlockPolicy::Clamp).
//   - Output length is round(frames x timeRatio) in both engines; callers still check it.
//
// Threads: [control][loader]. Allocates.

#include "segue/music/loops/LoopStretch.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace segue::music::detail {

enum class FinalBlock : uint8_t {
    WithLastBlock, // the workaround: process(lastBlock, n, true)
    EmptyCall,     // the documented pattern: every block with final = false, then an empty final call
};

enum class BlockPolicy : uint8_t {
    Clamp,    // blocks of at most maxProcessFrames
    Oversize, // feed blockFrames even when larger than maxProcessFrames (pins the corruption bug)
};

struct OfflineStretchSettings {
    double timeRatio = 1.0;
    double pitchScale = 1.0;
    StretchQuality quality = StretchQuality::Fast;
    int blockFrames = 4096;
    int maxProcessFrames = 4096;
    FinalBlock finalBlock = FinalBlock::WithLastBlock;
    BlockPolicy blockPolicy = BlockPolicy::Clamp;
};

// [any] Rubber Band option flags for a quality (offline or real time). Only with Rubber Band.
int rubberBandOptions(StretchQuality quality, int channels, bool realTime) noexcept;

// [control][loader] Stretches `frames` interleaved frames; returns everything Rubber Band produced
// (interleaved), not padded or cut. Counts one stretch (loopStretchCount). Built without Rubber Band
// (SEGUE_WITH_RUBBERBAND=OFF), it is varispeedOffline: the pitch follows the tempo, pitchScale is ignored.
std::vector<float> stretchOffline(const float* interleaved, int64_t frames, int channels, int sampleRate,
                                  const OfflineStretchSettings& settings);

// [control][loader] The stretcher of builds without Rubber Band, in every build (tests run it): resamples
// `frames` interleaved frames (1 or 2 channels) to exactly round(frames x timeRatio) frames through the
// engine's band-limited sinc kernel, like a tape or a turntable: tempo and pitch change together, so a loop
// still lands on the beat grid but plays 12 x log2(1 / timeRatio) semitones off. Counts one stretch.
std::vector<float> varispeedOffline(const float* interleaved, int64_t frames, int channels,
                                    const OfflineStretchSettings& settings);

// [any] Adds one to loopStretchCount.
void countStretch() noexcept;

// [control][loader] Renders one seamless repetition of a loop (see LoopStretch.h): wrapped context,
// cut at round(P x ratio) with P x ratio == outputFrames exactly, continuation crossfaded into the head.
// `seam` = false renders the loop alone in one pass and cuts it (the naive method; tests compare).
enum class SeamMode : uint8_t { WrapAndCrossfade, Naive };
std::vector<float> renderSeamlessLoop(const float* interleaved, int64_t loopFrames, int channels,
                                      int sampleRate, int64_t outputFrames, double pitchScale,
                                      StretchQuality quality, SeamMode seam = SeamMode::WrapAndCrossfade);

// [control][loader] The loop repeated from its first frame and laid along a changing tempo: loop beat t
// (t x loopFrames / loopBeats source frames after the loop's start) lands on output frame
// outputFrameOfBeat(t) (increasing, 0 at t = 0). Rubber Band's key-frame maps drift by hundreds of frames
// (3.1.2, both engines), so each 1/segmentsPerBeat beat is its own constant-ratio stretch with wrapped
// context on both sides, cut to its exact frames and crossfaded into the next over 256 frames: exact at
// every segment boundary, linear in between. The result is outputFrameOfBeat(beats) frames long.
std::vector<float> renderLoopAlongTempo(const float* interleaved, int64_t loopFrames, double loopBeats,
                                        int channels, int sampleRate, double beats,
                                        const std::function<int64_t(double)>& outputFrameOfBeat,
                                        int segmentsPerBeat, double pitchScale, StretchQuality quality);

} // namespace segue::music::detail
