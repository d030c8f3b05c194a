#pragma once
// VoiceParameterRunner: the voice parameters of a scene instance ("scope": "voice", docs/parameters.md),
// owned by its SceneTimeline. [control]
//
// Each voice of a sound that a voice parameter targets has its own value of each of its sound's
// parameters, starting at the default: the voice starts where the defaults put its gain, pitch and pan
// (startParams), and a set moves that voice's value at the parameter's seek speed, as a global parameter
// moves (ParameterRunner): from the first grid point of kParameterGridFrames scene frames at or after the
// set (and after the voice's start), each driven property is sent as per-sample ramps from one grid
// point's value to the next, every command at an explicit frame, so the same sets render bit-identically
// at any block size. A voice's bookkeeping is freed at the first dispatch after the engine says it ended.
#include "scene/ParameterMotion.h"
#include "segue/core/Scene.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace segue {

class VoiceParameterRunner {
public:
    explicit VoiceParameterRunner(const SceneDesc& scene);

    bool declares(const std::string& id) const;         // a voice parameter of the scene
    bool hasParameters(const std::string& sound) const; // a voice parameter targets this sound
    PlayParams startParams(const std::string& sound, const PlayParams& play) const;
    void track(VoiceHandle voice, const std::string& sound, const PlayParams& play, int64_t startFrame);
    Result<void> set(VoiceHandle voice, const std::string& id, double value, int64_t atFrame);
    Result<double> target(VoiceHandle voice, const std::string& id) const;
    // Frees ended voices, then sends every grid point before `untilFrame` (scene frames).
    void dispatch(Engine& engine, int64_t untilFrame);
    bool idle() const noexcept;
    bool tracks(VoiceHandle voice) const { return m_voices.count(voice.id) != 0; }
    size_t voices() const noexcept { return m_voices.size(); }

private:
    static constexpr int kProperties = 5; // gain (dB), pitch (semitones), pan, occlusion, obstruction
    using Motion = motion::Motion;
    struct Driver {
        int param = 0; // index into SoundParameters::params
        const mix::Curve* curve = nullptr;
    };
    struct SoundParameters {
        std::string sound;
        std::vector<const SceneParameter*> params;
        std::array<std::vector<Driver>, kProperties> drivers;
    };
    struct ParamState {
        std::vector<Motion> motions; // by start
        double target = 0.0;
    };
    struct PropertyState {
        int64_t next = 0;   // the next grid point to send
        int64_t until = -1; // the last frame to send (next > until: idle)
        bool fresh = false; // activated and nothing sent since
    };
    struct Voice {
        VoiceHandle handle{};
        int sound = 0; // index into m_sounds
        int64_t startFrame = 0;
        std::array<double, kProperties> base{}; // the play's own gain, pitch, pan, occlusion, obstruction
        std::vector<ParamState> params;
        std::array<PropertyState, kProperties> properties{};
    };

    const SoundParameters* findSound(const std::string& sound) const;
    // At `frame`, or just `before` it (motion::valueAt).
    double valueAt(const SceneParameter& desc, const ParamState& param, int64_t frame,
                   bool before = false) const noexcept;
    double propertyAt(const Voice& voice, int property, int64_t frame, bool before = false) const noexcept;
    // Sends property `property` of `voice` from `frame`: its value at `valueFrame` (`before` it: a ramp's
    // end), reached over rampFrames.
    void send(Engine& engine, const Voice& voice, int property, int64_t frame, int64_t valueFrame,
              bool before, int64_t rampFrames) const;

    int m_sampleRate;
    std::vector<std::string> m_ids; // the voice parameters, in file order
    std::vector<SoundParameters> m_sounds;
    std::map<uint32_t, Voice> m_voices; // by voice id (an ordered map: sends in the same order every run)
    int64_t m_dispatched = 0;           // every frame below this has been sent
};

} // namespace segue
