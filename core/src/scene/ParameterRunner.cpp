#include "scene/ParameterRunner.h"

#include "nodes/BuiltinNodes.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segue {

namespace {
constexpr double kMinBusGainDb = -144.0, kMaxBusGainDb = 24.0;
int64_t nextGridPoint(int64_t frame) {
    return (frame / kParameterGridFrames + 1) * kParameterGridFrames;
}
} // namespace

ParameterRunner::ParameterRunner(const SceneDesc& scene, const SceneInstance& instance)
    : m_instance(&instance), m_sampleRate(scene.sampleRate) {
    for (const SceneParameter& p : scene.parameters) {
        m_params.push_back(&p);
        m_tracks.push_back(Track{{}, p.defaultValue, p.defaultValue});
    }
    // Snapshots in the order they apply: priority, then file order.
    std::vector<size_t> order(scene.snapshots.size());
    for (size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return scene.snapshots[a].priority < scene.snapshots[b].priority;
    });
    for (size_t i : order) {
        const SceneSnapshot& s = scene.snapshots[i];
        const double initial = s.active ? 1.0 : 0.0;
        m_snapshots.push_back(Snapshot{&s, int(m_tracks.size()), Driver{-1, nullptr}});
        m_tracks.push_back(Track{{}, initial, initial});
    }
    const auto busOf = [&](const std::string& id) {
        const auto it = instance.buses.find(id);
        return it == instance.buses.end() ? BusHandle{} : it->second;
    };
    const auto baseGain = [&](const std::string& id) {
        for (const SceneBus& b : scene.buses)
            if (b.id == id) return b.gainDb;
        return 0.0;
    };
    for (size_t i = 0; i < scene.parameters.size(); ++i)
        for (const SceneParameterTarget& t : scene.parameters[i].targets) {
            if (scene.parameters[i].scope == ParameterScope::Voice) break; // VoiceParameterRunner's
            if (t.kind == ParameterTargetKind::Extension) {
                addExtensionTarget(instance, int(i), t);
                continue;
            }
            if (t.kind == ParameterTargetKind::SnapshotIntensity) {
                for (Snapshot& s : m_snapshots)
                    if (s.desc->id == t.snapshot) s.intensity = Driver{int(i), &t.curve};
                continue;
            }
            const bool gain =
                t.kind == ParameterTargetKind::BusGain || t.kind == ParameterTargetKind::SendGain;
            Property key;
            key.kind = t.kind;
            key.bus = busOf(t.bus);
            key.sendTarget = t.kind == ParameterTargetKind::SendGain ? busOf(t.send) : BusHandle{};
            key.insert = t.insert;
            key.parameterId = t.parameterId;
            key.baseValue = t.kind == ParameterTargetKind::BusGain ? baseGain(t.bus) : t.initialValue;
            key.minValue = gain ? kMinBusGainDb : t.minValue;
            key.maxValue = gain ? kMaxBusGainDb : t.maxValue;
            Property& p = property(key);
            p.drivers.push_back(Driver{int(i), &t.curve});
            p.tracks.push_back(int(i));
        }
    for (size_t j = 0; j < m_snapshots.size(); ++j)
        for (const SceneSnapshotTarget& t : m_snapshots[j].desc->targets) {
            const bool gain = t.kind != SnapshotTargetKind::InsertParameter;
            Property key;
            key.kind = t.kind == SnapshotTargetKind::BusGain    ? ParameterTargetKind::BusGain
                       : t.kind == SnapshotTargetKind::SendGain ? ParameterTargetKind::SendGain
                                                                : ParameterTargetKind::InsertParameter;
            key.bus = busOf(t.bus);
            key.sendTarget = t.kind == SnapshotTargetKind::SendGain ? busOf(t.send) : BusHandle{};
            key.insert = t.insert;
            key.parameterId = t.parameterId;
            key.baseValue = t.kind == SnapshotTargetKind::BusGain ? baseGain(t.bus) : t.initialValue;
            key.minValue = gain ? kMinBusGainDb : t.minValue;
            key.maxValue = gain ? kMaxBusGainDb : t.maxValue;
            Property& p = property(key);
            p.layers.push_back(Layer{int(j), t.value});
            p.tracks.push_back(m_snapshots[j].track);
            if (m_snapshots[j].intensity.param >= 0) p.tracks.push_back(m_snapshots[j].intensity.param);
        }
    // A set finds its parameter and the properties it moves without a search (the game may set a thousand
    // parameters every frame).
    for (size_t i = 0; i < m_params.size(); ++i)
        m_paramIndex.emplace(m_params[i]->id, int(i));
    m_propertiesOf.resize(m_tracks.size());
    // Drivers of one track through equal curves share one evaluation per grid point.
    m_drivenOf.assign(m_tracks.size(), {});
    const auto sameCurve = [](const mix::Curve& a, const mix::Curve& b) {
        return std::equal(a.points().begin(), a.points().end(), b.points().begin(), b.points().end(),
                          [](const mix::CurvePoint& x, const mix::CurvePoint& y) {
                              return x.x == y.x && x.y == y.y && x.shape == y.shape && x.base == y.base;
                          });
    };
    for (Property& p : m_properties)
        for (Driver& d : p.drivers) {
            std::vector<int>& shared = m_drivenOf[size_t(d.param)];
            const auto it = std::find_if(shared.begin(), shared.end(), [&](int k) {
                return sameCurve(*m_driven[size_t(k)].curve, *d.curve);
            });
            if (it != shared.end()) {
                d.driven = *it;
            } else {
                d.driven = int(m_driven.size());
                shared.push_back(d.driven);
                m_driven.push_back(Driven{d.param, d.curve});
            }
        }
    m_cacheKey.assign(m_driven.size(), INT64_MIN);
    m_cacheValidFrom.assign(m_driven.size(), INT64_MAX);
    m_cacheValue.assign(m_driven.size(), 0.0);
    m_listed.assign(m_properties.size(), 0);
    for (size_t k = 0; k < m_properties.size(); ++k) {
        Property& p = m_properties[k];
        std::sort(p.tracks.begin(), p.tracks.end());
        p.tracks.erase(std::unique(p.tracks.begin(), p.tracks.end()), p.tracks.end());
        for (const int track : p.tracks)
            m_propertiesOf[size_t(track)].push_back(int(k));
    }
}

// A module's target: driven through the extension that resolves it (none: the module is not there).
void ParameterRunner::addExtensionTarget(const SceneInstance& instance, int param,
                                         const SceneParameterTarget& target) {
    for (const auto& extension : instance.extensions)
        if (const int index = extension->resolveParameterTarget(target); index >= 0) {
            Property p;
            p.kind = ParameterTargetKind::Extension;
            p.extension = extension.get();
            p.extensionTarget = index;
            p.drivers.push_back(Driver{param, &target.curve});
            p.tracks.push_back(param);
            p.minValue = -std::numeric_limits<double>::infinity();
            p.maxValue = std::numeric_limits<double>::infinity();
            m_properties.push_back(p);
            return;
        }
}

// The property `key` stands for (one per bus gain: its drivers add up; one per mute and insert
// parameter), made from `key` when there is none yet.
ParameterRunner::Property& ParameterRunner::property(const Property& key) {
    const auto same = [&](const Property& p) {
        return p.kind == key.kind && p.bus.id == key.bus.id && p.sendTarget.id == key.sendTarget.id &&
               (key.kind != ParameterTargetKind::InsertParameter ||
                (p.insert == key.insert && p.parameterId == key.parameterId));
    };
    const auto it = std::find_if(m_properties.begin(), m_properties.end(), same);
    if (it != m_properties.end()) return *it;
    m_properties.push_back(key);
    return m_properties.back();
}

Result<int> ParameterRunner::find(const std::string& id) const {
    if (const auto found = m_paramIndex.find(id); found != m_paramIndex.end()) return found->second;
    std::string ids;
    for (size_t i = 0; i < m_params.size(); ++i) {
        if (m_params[i]->id == id) return int(i);
        ids += (ids.empty() ? "" : ", ") + m_params[i]->id;
    }
    return makeError(ErrorCode::NotFound, "no game parameter '" + id + "' (the scene has: " +
                                              (ids.empty() ? std::string("none") : ids) + ")");
}

Result<int> ParameterRunner::findSnapshot(const std::string& id) const {
    std::string ids;
    for (size_t i = 0; i < m_snapshots.size(); ++i) {
        if (m_snapshots[i].desc->id == id) return int(i);
        ids += (ids.empty() ? "" : ", ") + m_snapshots[i].desc->id;
    }
    return makeError(ErrorCode::NotFound, "no snapshot '" + id + "' (the scene has: " +
                                              (ids.empty() ? std::string("none") : ids) + ")");
}

double ParameterRunner::valueAt(const Track& track, int64_t frame, bool before) const noexcept {
    return motion::valueAt(track.motions, track.initial, frame, before);
}

double ParameterRunner::weightAt(const Snapshot& snapshot, int64_t frame, bool before) const noexcept {
    const double envelope = valueAt(m_tracks[size_t(snapshot.track)], frame, before);
    if (snapshot.intensity.param < 0 || envelope == 0.0) return envelope;
    const double intensity = snapshot.intensity.curve->evaluate(
        valueAt(m_tracks[size_t(snapshot.intensity.param)], frame, before));
    return envelope * std::clamp(intensity, 0.0, 1.0);
}

inline double ParameterRunner::drivenAt(const Driver& d, int64_t frame, bool before) const noexcept {
    if (d.driven < 0) return d.curve->evaluate(valueAt(m_tracks[size_t(d.param)], frame, before));
    const size_t k = size_t(d.driven);
    const int64_t key = 2 * frame + (before ? 1 : 0);
    if (key == m_cacheKey[k] || key >= m_cacheValidFrom[k]) [[likely]]
        return m_cacheValue[k];
    const Track& track = m_tracks[size_t(d.param)];
    const double value = d.curve->evaluate(valueAt(track, frame, before));
    m_cacheKey[k] = key;
    m_cacheValue[k] = value;
    // Past the last motion's end (strictly: a jump at the end has another value just before it) the
    // track, and so this value, holds until the next move.
    const int64_t end = track.motions.empty() ? INT64_MIN / 4 : track.motions.back().end;
    m_cacheValidFrom[k] = frame > end ? 2 * end + 2 : INT64_MAX;
    return value;
}

double ParameterRunner::propertyAt(const Property& property, int64_t frame, bool before) const noexcept {
    const auto driven = [&](const Driver& d) { return drivenAt(d, frame, before); };
    if (property.kind == ParameterTargetKind::BusMute) return driven(property.drivers.front());
    double v = property.baseValue;
    if (property.kind == ParameterTargetKind::BusGain || property.kind == ParameterTargetKind::SendGain) {
        for (const Driver& d : property.drivers)
            v += driven(d);
    } else if (!property.drivers.empty()) {
        v = driven(property.drivers.front());
    }
    for (const Layer& layer : property.layers) {
        const Snapshot& snapshot = m_snapshots[size_t(layer.snapshot)];
        const double w = weightAt(snapshot, frame, before);
        if (w == 0.0) continue;
        if (snapshot.desc->mode == SnapshotMode::Override)
            v += w * (layer.value - v);
        else
            v += w * layer.value;
    }
    return std::clamp(v, property.minValue, property.maxValue);
}

void ParameterRunner::move(int index, double value, double perSecond, int64_t atFrame) {
    Track& track = m_tracks[size_t(index)];
    // On the grid: a set never falls inside a segment already sent, so what is sent does not depend on
    // how the frames were split into blocks.
    const int64_t frame = motion::startFrame(atFrame, m_dispatched);
    // A set to the value the track already rests at (a game that sets every parameter every frame) moves
    // nothing and schedules nothing.
    if (motion::restsAt(track.motions, track.initial, frame, value)) {
        track.target = value;
        return;
    }
    const int64_t frames =
        motion::retarget(track.motions, track.initial, frame, value, perSecond, m_sampleRate);
    track.target = value;
    for (const int k : m_drivenOf[size_t(index)]) { // its cached values no longer hold
        m_cacheKey[size_t(k)] = INT64_MIN;
        m_cacheValidFrom[size_t(k)] = INT64_MAX;
    }
    for (const int k : m_propertiesOf[size_t(index)]) {
        Property& p = m_properties[size_t(k)];
        if (!m_listed[size_t(k)]) {
            m_listed[size_t(k)] = 1;
            m_active.push_back(k);
        }
        if (p.next > p.until) { // idle: start at the set's frame
            p.next = frame;
            p.until = frame + frames;
            p.fresh = true;
        } else {
            p.next = std::min(p.next, frame);
            p.until = std::max(p.until, frame + frames);
        }
    }
}

Result<void> ParameterRunner::set(const std::string& id, double value, int64_t atFrame) {
    Result<int> index = find(id);
    if (!index) return std::move(index).error();
    return set(*index, value, atFrame);
}

Result<void> ParameterRunner::set(int index, double value, int64_t atFrame) {
    if (index < 0 || size_t(index) >= m_params.size())
        return makeError(ErrorCode::NotFound, "no game parameter with index " + std::to_string(index) +
                                                  " (the scene has " + std::to_string(m_params.size()) + ")");
    const SceneParameter& desc = *m_params[size_t(index)];
    if (!(value >= desc.minValue && value <= desc.maxValue))
        return makeError(ErrorCode::InvalidArgument, "game parameter '" + desc.id + "': expected " +
                                                         nodes::formatNumber(desc.minValue) + " to " +
                                                         nodes::formatNumber(desc.maxValue) + ", found " +
                                                         nodes::formatNumber(value));
    move(index, value, desc.seekPerSecond, atFrame);
    return {};
}

Result<void> ParameterRunner::setSnapshot(const std::string& id, bool active, int64_t atFrame) {
    Result<int> index = findSnapshot(id);
    if (!index) return std::move(index).error();
    const Snapshot& snapshot = m_snapshots[size_t(*index)];
    const double seconds = active ? snapshot.desc->fadeInSeconds : snapshot.desc->fadeOutSeconds;
    move(snapshot.track, active ? 1.0 : 0.0, seconds > 0.0 ? 1.0 / seconds : 0.0, atFrame);
    return {};
}

Result<double> ParameterRunner::busGainDb(const std::string& bus, int64_t frame) const {
    const auto it = m_instance->buses.find(bus);
    if (it != m_instance->buses.end())
        for (const Property& p : m_properties)
            if (p.kind == ParameterTargetKind::BusGain && p.bus.id == it->second.id)
                return propertyAt(p, frame < 0 ? m_dispatched : frame);
    return makeError(ErrorCode::NotFound, "no parameter or snapshot drives the gain of bus '" + bus + "'");
}

Result<bool> ParameterRunner::snapshotActive(const std::string& id) const {
    Result<int> index = findSnapshot(id);
    if (!index) return std::move(index).error();
    return m_tracks[size_t(m_snapshots[size_t(*index)].track)].target > 0.5;
}

Result<double> ParameterRunner::snapshotWeight(const std::string& id, int64_t frame) const {
    Result<int> index = findSnapshot(id);
    if (!index) return std::move(index).error();
    return weightAt(m_snapshots[size_t(*index)], frame < 0 ? m_dispatched : frame);
}

Result<double> ParameterRunner::target(const std::string& id) const {
    Result<int> index = find(id);
    if (!index) return std::move(index).error();
    return m_tracks[size_t(*index)].target;
}

bool ParameterRunner::idle() const noexcept {
    return std::all_of(m_properties.begin(), m_properties.end(),
                       [](const Property& p) { return p.next > p.until; });
}

void ParameterRunner::dispatch(Engine& engine, int64_t untilFrame) {
    if (!m_started && untilFrame > m_dispatched) {
        // Every property starts where its drivers' defaults put it, at the first frame sent.
        m_started = true;
        for (Property& p : m_properties) {
            const double v = propertyAt(p, m_dispatched);
            switch (p.kind) {
            case ParameterTargetKind::BusGain:
                engine.setBusGain(p.bus, v, m_dispatched, 0);
                break;
            case ParameterTargetKind::SendGain:
                engine.setSendGain(p.bus, p.sendTarget, v, m_dispatched, 0);
                break;
            case ParameterTargetKind::BusMute:
                p.muted = v >= 0.5;
                engine.setBusMute(p.bus, p.muted, m_dispatched);
                break;
            case ParameterTargetKind::InsertParameter:
                engine.setInsertParameter(p.bus, p.insert, p.parameterId, v, m_dispatched);
                break;
            case ParameterTargetKind::Extension:
                p.extension->driveParameterTarget(p.extensionTarget, v, m_dispatched, 0);
                break;
            default: // a snapshot's intensity weighs its layers; voice targets: VoiceParameterRunner
                break;
            }
        }
    }
    // Grid cell by grid cell across the properties, so a driver shared by several of them is evaluated
    // once per grid point; each property's commands keep their order.
    if (!m_active.empty()) {
        int64_t first = untilFrame;
        for (const int k : m_active)
            first = std::min(first, m_properties[size_t(k)].next);
        for (int64_t cell = first / kParameterGridFrames * kParameterGridFrames; cell < untilFrame;
             cell += kParameterGridFrames) {
            const int64_t cellEnd = std::min(cell + kParameterGridFrames, untilFrame);
            for (const int k : m_active)
                dispatchProperty(engine, m_properties[size_t(k)], cellEnd);
        }
        std::erase_if(m_active, [&](int k) {
            const Property& p = m_properties[size_t(k)];
            if (p.next <= p.until) return false;
            m_listed[size_t(k)] = 0;
            return true;
        });
    }
    m_dispatched = std::max(m_dispatched, untilFrame);
    // Motions wholly in the past are no longer needed, except the last of each parameter.
    for (Track& track : m_tracks)
        motion::forget(track.motions, m_dispatched);
}

void ParameterRunner::dispatchProperty(Engine& engine, Property& p, int64_t untilFrame) {
    while (p.next <= p.until && p.next < untilFrame) {
        const int64_t g0 = p.next;
        const int64_t g1 = g0 == p.until ? p.until + 1 : std::min(nextGridPoint(g0), p.until);
        switch (p.kind) {
        case ParameterTargetKind::BusGain:
            if (g0 == p.until) {
                if (p.fresh) engine.setBusGain(p.bus, propertyAt(p, g0), g0, -1); // a step, smoothed
            } else {
                // A per-sample ramp to the value just before the next point: a jump set at that
                // point (which may come after this segment was sent) starts there.
                engine.setBusGain(p.bus, propertyAt(p, g1, true), g0, g1 - g0);
            }
            break;
        case ParameterTargetKind::SendGain: // as a bus gain
            if (g0 == p.until) {
                if (p.fresh) engine.setSendGain(p.bus, p.sendTarget, propertyAt(p, g0), g0, -1);
            } else {
                engine.setSendGain(p.bus, p.sendTarget, propertyAt(p, g1, true), g0, g1 - g0);
            }
            break;
        case ParameterTargetKind::BusMute: {
            const bool muted = propertyAt(p, g0) >= 0.5;
            if (muted != p.muted) engine.setBusMute(p.bus, muted, g0);
            p.muted = muted;
            break;
        }
        case ParameterTargetKind::InsertParameter:
            engine.setInsertParameter(p.bus, p.insert, p.parameterId, propertyAt(p, g0), g0);
            break;
        case ParameterTargetKind::Extension: // as a bus gain: ramps to each grid point's value
            if (g0 != p.until)
                p.extension->driveParameterTarget(p.extensionTarget, propertyAt(p, g1, true), g0, g1 - g0);
            else if (p.fresh)
                p.extension->driveParameterTarget(p.extensionTarget, propertyAt(p, g0), g0, 0);
            break;
        default:
            break;
        }
        p.fresh = false;
        p.next = g1;
    }
}

} // namespace segue
