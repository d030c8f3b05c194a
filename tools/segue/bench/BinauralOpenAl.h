#pragma once
// OpenAL Soft's HRTF mode through its loopback device (ALC_SOFT_loopback + ALC_SOFT_HRTF), the peer of
// `segue bench binaural`: the same moving sources rendered offline, and its impulse response at a
// direction. Built only when SEGUE_HAVE_OPENAL is defined; elsewhere open() says why it cannot run.
//
// Threads: [control], the CLI's thread (OpenAL's loopback renders on the calling thread).

#include "segue/core/spatial/Vec3.h"

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace segue::cli {

class BinauralOpenAl {
public:
    BinauralOpenAl();
    ~BinauralOpenAl();
    BinauralOpenAl(const BinauralOpenAl&) = delete;
    BinauralOpenAl& operator=(const BinauralOpenAl&) = delete;

    // Opens a 48 kHz stereo float loopback device with HRTF required and room for `sources` mono
    // sources; false with `error` set when OpenAL Soft, the extensions or HRTF are missing.
    bool open(int sampleRate, int sources, std::string& error);
    // The HRTF OpenAL chose (ALC_HRTF_SPECIFIER_SOFT).
    const std::string& hrtfName() const noexcept { return m_hrtfName; }

    // Plays `voices` looped sources of `signal` (mono, at the device rate) at `gain` each, the source
    // v starting at offsets[v]; directions(v, update) gives the unit direction of source v at each update
    // (every updateFrames frames). Renders `updates` updates; the thread CPU seconds spent inside
    // alcRenderSamplesSOFT (its mixing and its per-update HRTF work) go to renderSeconds, the
    // alSource3f calls to updateSeconds; the stereo output (interleaved) of the last `keepFrames` frames
    // goes to `kept`.
    struct Run {
        double renderSeconds = 0.0, updateSeconds = 0.0;
        int sources = 0; // sources that were created and played
        std::vector<float> kept;
    };
    template <class Directions>
    Run run(const std::vector<float>& signal, int voices, float gain, const std::vector<int>& offsets,
            Directions&& directions, int updateFrames, int updates, int keepFrames);

    // The stereo response (left, right) of a source at `direction` (1 m, no distance attenuation) to a
    // unit impulse, `frames` frames from the impulse on, after the source has settled.
    bool impulseResponse(const spatial::Vec3& direction, int frames, std::vector<double>& left,
                         std::vector<double>& right);

private:
    struct Impl;
    Run runImpl(const std::vector<float>& signal, int voices, float gain, const std::vector<int>& offsets,
                const void* context, spatial::Vec3 (*direction)(const void*, int, int), int updateFrames,
                int updates, int keepFrames);
    std::unique_ptr<Impl> m_impl;
    std::string m_hrtfName;
};

template <class Directions>
BinauralOpenAl::Run BinauralOpenAl::run(const std::vector<float>& signal, int voices, float gain,
                                        const std::vector<int>& offsets, Directions&& directions,
                                        int updateFrames, int updates, int keepFrames) {
    using D = std::remove_reference_t<Directions>;
    return runImpl(
        signal, voices, gain, offsets, &directions,
        [](const void* c, int v, int u) { return (*static_cast<const D*>(c))(v, u); }, updateFrames, updates,
        keepFrames);
}

} // namespace segue::cli
