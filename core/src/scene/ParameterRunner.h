#pragma once
// ParameterRunner: a scene instance's game parameters and snapshots at run time (docs/parameters.md),
// owned by its SceneTimeline. [control]
//
// Each game parameter and each snapshot's fade envelope is a track: a value over scene frames made of
// straight motions. A set at frame F starts a motion from the value in effect at F to the new value, at
// the parameter's seek speed or the snapshot's fade rate (at once when it is 0); a later set replaces the
// motions from its frame on. Each driven property (a bus's gain, a send's gain, a bus's mute, an insert
// parameter, a module's target such as the music intensity) is a
// pure function of the tracks it depends on, and is sent on the grid of kParameterGridFrames scene frames
// while one of them moves: a bus gain as per-sample ramps from one grid point's value to the next, an
// insert parameter as its value at each grid point, a mute when it changes. Every command carries an
// explicit frame, so a script of sets renders bit-identically at any block size.
#include "scene/ParameterMotion.h"
#include "segue/core/Scene.h"

#include <string>
#include <unordered_map>
#include <vector>

namespace segue {

class ParameterRunner {
public:
    ParameterRunner(const SceneDesc& scene, const SceneInstance& instance);

    Result<void> set(const std::string& id, double value, int64_t atFrame);
    // The index of parameter `id` (into the scene's parameters), and a set by index: no lookup by name.
    Result<int> index(const std::string& id) const { return find(id); }
    Result<void> set(int index, double value, int64_t atFrame);
    // Whether `index` is one of the scene's global parameters.
    bool global(int index) const noexcept {
        return index >= 0 && size_t(index) < m_params.size() &&
               m_params[size_t(index)]->scope == ParameterScope::Global;
    }
    Result<double> target(const std::string& id) const;
    // Starts (fades in) or stops (fades out) snapshot `id` from scene frame atFrame (on the grid).
    Result<void> setSnapshot(const std::string& id, bool active, int64_t atFrame);
    Result<bool> snapshotActive(const std::string& id) const;
    // The weight (envelope times intensity, 0..1) of snapshot `id` at scene frame `frame` (-1: the first
    // frame not yet dispatched).
    Result<double> snapshotWeight(const std::string& id, int64_t frame) const;
    // The gain in dB the parameters and snapshots give bus `bus` at scene frame `frame` (-1: the first frame
    // not yet dispatched); NotFound when nothing drives it.
    Result<double> busGainDb(const std::string& bus, int64_t frame) const;
    // Sends every grid point before `untilFrame` (scene frames; the engine's origin is the caller's).
    void dispatch(Engine& engine, int64_t untilFrame);
    bool idle() const noexcept;

private:
    using Motion = motion::Motion;
    // A parameter's value or a snapshot's envelope over scene frames.
    struct Track {
        std::vector<Motion> motions; // by start
        double initial = 0.0;        // before the first motion
        double target = 0.0;         // where the last set sends it
    };
    // A track seen through a curve ("a driven value"). Drivers with the same track and equal curves share
    // one, so that dispatch evaluates each once per grid point however many properties it drives; its
    // last value is cached (m_cache*), valid for its key, or for every key from m_cacheValidFrom on once
    // the track rests.
    struct Driven {
        int param = 0; // track index
        const mix::Curve* curve = nullptr;
    };
    struct Driver {
        int param = 0; // track index
        const mix::Curve* curve = nullptr;
        int driven = -1; // index into m_driven (-1: evaluated directly)
    };
    struct Snapshot {
        const SceneSnapshot* desc = nullptr;
        int track = 0;                 // its envelope's track
        Driver intensity{-1, nullptr}; // param -1: intensity 1
    };
    struct Layer {
        int snapshot = 0; // index into m_snapshots
        double value = 0.0;
    };
    struct Property {
        ParameterTargetKind kind = ParameterTargetKind::BusGain;
        BusHandle bus{};
        BusHandle sendTarget{};              // SendGain
        SceneExtension* extension = nullptr; // Extension: the module's extension and its index for the target
        int extensionTarget = -1;
        int insert = 0;
        uint32_t parameterId = 0;
        double baseValue =
            0.0; // a gain: its own gain_db in the scene; InsertParameter: the insert's own value
        double minValue = 0.0, maxValue = 0.0; // the clamp after the snapshots
        std::vector<Driver> drivers;
        std::vector<Layer> layers; // in the order they apply (priority, then file order)
        std::vector<int> tracks;   // every track the property's value depends on
        int64_t next = 0;          // the next grid point to send
        int64_t until = -1;        // the last frame to send (next > until: idle)
        bool fresh = false;        // activated and nothing sent since
        bool muted = false;        // BusMute: as last sent
    };

    // At `frame`, or `before` it (its left limit: the jumps set at `frame` not yet made).
    double valueAt(const Track& track, int64_t frame, bool before = false) const noexcept;
    double weightAt(const Snapshot& snapshot, int64_t frame, bool before = false) const noexcept;
    double propertyAt(const Property& property, int64_t frame, bool before = false) const noexcept;
    Property& property(const Property& key);
    double drivenAt(const Driver& driver, int64_t frame, bool before) const noexcept;
    // Sends property `p`'s grid points before `untilFrame`.
    void dispatchProperty(Engine& engine, Property& p, int64_t untilFrame);
    // Moves track `index` to `value` from the grid point at or after atFrame, at `perSecond` (0: a jump),
    // and schedules every property that depends on it.
    void move(int index, double value, double perSecond, int64_t atFrame);
    void addExtensionTarget(const SceneInstance& instance, int param, const SceneParameterTarget& target);
    Result<int> find(const std::string& id) const;
    Result<int> findSnapshot(const std::string& id) const;

    const SceneInstance* m_instance;
    int m_sampleRate;
    std::vector<const SceneParameter*> m_params; // track i < m_params.size() is parameter i
    std::vector<Snapshot> m_snapshots;
    std::vector<Track> m_tracks;
    std::vector<Property> m_properties;
    std::unordered_map<std::string, int> m_paramIndex; // id -> index into m_params
    std::vector<std::vector<int>> m_propertiesOf;      // per track: the properties that depend on it
    std::vector<Driven> m_driven;                      // the distinct (track, curve) pairs of the drivers
    std::vector<std::vector<int>> m_drivenOf;          // per track: its Driven values
    // The caches of the Driven values, by index, kept apart so a sum over hundreds of drivers stays in
    // cache: the key of the value (2 frame + before), the key from which it holds for good (INT64_MAX:
    // the track still moves), the value.
    mutable std::vector<int64_t> m_cacheKey, m_cacheValidFrom;
    mutable std::vector<double> m_cacheValue;
    std::vector<int> m_active;  // properties with grid points still to send
    std::vector<char> m_listed; // per property: in m_active
    int64_t m_dispatched = 0;   // every frame below this has been sent
    bool m_started = false;     // the initial values have been sent
};

} // namespace segue
