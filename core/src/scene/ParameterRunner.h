#pragma once
// ParameterRunner: a scene instance's game parameters at run time (docs/parameters.md), owned by its
// SceneTimeline. [control]
//
// A set at frame F starts a motion from the value in effect at F to the new value, at the parameter's seek
// speed (at once when it is 0); a later set replaces the motions from its frame on. Each driven property
// (a bus's gain, a bus's mute, an insert parameter, a module's target) is sent on the grid of
// kParameterGridFrames scene frames while one of its drivers moves: a bus gain as per-sample ramps from one
// grid point's value to the next, an insert parameter as its value at each grid point, a mute when it
// changes. Every command carries an explicit frame, so a parameter script renders bit-identically at any
// block size.
#include "segue/core/Scene.h"

#include <string>
#include <unordered_map>
#include <vector>

namespace segue {

class ParameterRunner {
public:
    ParameterRunner(const SceneDesc& scene, const SceneInstance& instance);

    Result<void> set(const std::string& id, double value, int64_t atFrame);
    Result<double> target(const std::string& id) const;
    // Sends every grid point before `untilFrame` (scene frames; the engine's origin is the caller's).
    void dispatch(Engine& engine, int64_t untilFrame);
    bool idle() const noexcept;

private:
    struct Motion {
        int64_t start = 0, end = 0;
        double from = 0.0, to = 0.0;
    };
    struct Param {
        const SceneParameter* desc = nullptr;
        std::vector<Motion> motions; // by start
        double target = 0.0;
    };
    struct Driver {
        int param = 0;
        const mix::Curve* curve = nullptr;
    };
    struct Property {
        ParameterTargetKind kind = ParameterTargetKind::BusGain;
        BusHandle bus{};
        int insert = 0;
        uint32_t parameterId = 0;
        double baseDb = 0.0;                 // BusGain: the bus's own gain_db
        SceneExtension* extension = nullptr; // Extension: the module's extension and its index for the target
        int extensionTarget = -1;
        std::vector<Driver> drivers;
        int64_t next = 0;   // the next grid point to send
        int64_t until = -1; // the last frame to send (next > until: idle)
        bool fresh = false; // activated and nothing sent since
        bool muted = false; // BusMute: as last sent
    };

    double valueAt(const Param& param, int64_t frame) const noexcept;
    double propertyAt(const Property& property, int64_t frame) const noexcept;
    void addExtensionTarget(const SceneInstance& instance, int param, const SceneParameterTarget& target);
    Result<int> find(const std::string& id) const;

    int m_sampleRate;
    std::vector<Param> m_params;
    std::vector<Property> m_properties;
    std::unordered_map<std::string, int> m_paramIndex; // id -> index into m_params
    std::vector<std::vector<int>> m_propertiesOf;      // per parameter: the properties it drives
    int64_t m_dispatched = 0;                          // every frame below this has been sent
    bool m_started = false;                            // the initial values have been sent
};

} // namespace segue
