#include "scene/ParameterRunner.h"

#include "nodes/BuiltinNodes.h"

#include <algorithm>
#include <cmath>

namespace segue {

namespace {
constexpr double kMinBusGainDb = -144.0, kMaxBusGainDb = 24.0;
int64_t nextGridPoint(int64_t frame) {
    return (frame / kParameterGridFrames + 1) * kParameterGridFrames;
}
} // namespace

ParameterRunner::ParameterRunner(const SceneDesc& scene, const SceneInstance& instance)
    : m_sampleRate(scene.sampleRate) {
    for (const SceneParameter& p : scene.parameters)
        m_params.push_back(Param{&p, {}, p.defaultValue});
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
            const BusHandle bus = busOf(t.bus);
            // One property per bus gain (its drivers add up), one per mute and insert parameter.
            auto same = [&](const Property& p) {
                return p.kind == t.kind && p.bus.id == bus.id &&
                       (t.kind != ParameterTargetKind::InsertParameter ||
                        (p.insert == t.insert && p.parameterId == t.parameterId));
            };
            auto it = std::find_if(m_properties.begin(), m_properties.end(), same);
            if (it == m_properties.end()) {
                Property p;
                p.kind = t.kind;
                p.bus = bus;
                p.insert = t.insert;
                p.parameterId = t.parameterId;
                p.baseDb = baseGain(t.bus);
                m_properties.push_back(p);
                it = m_properties.end() - 1;
            }
            it->drivers.push_back(Driver{int(i), &t.curve});
        }
    // A set finds its parameter and the properties it drives without a search (the game may set a thousand
    // parameters every frame).
    m_propertiesOf.resize(m_params.size());
    for (size_t i = 0; i < m_params.size(); ++i)
        m_paramIndex.emplace(m_params[i].desc->id, int(i));
    for (size_t k = 0; k < m_properties.size(); ++k)
        for (const Driver& d : m_properties[k].drivers) {
            std::vector<int>& of = m_propertiesOf[size_t(d.param)];
            if (of.empty() || of.back() != int(k)) of.push_back(int(k));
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
            m_properties.push_back(p);
            return;
        }
}

Result<int> ParameterRunner::find(const std::string& id) const {
    if (const auto found = m_paramIndex.find(id); found != m_paramIndex.end()) return found->second;
    std::string ids;
    for (size_t i = 0; i < m_params.size(); ++i)
        ids += (ids.empty() ? "" : ", ") + m_params[i].desc->id;
    return makeError(ErrorCode::NotFound, "no game parameter '" + id + "' (the scene has: " + ids + ")");
}

double ParameterRunner::valueAt(const Param& param, int64_t frame) const noexcept {
    const Motion* m = nullptr;
    for (const Motion& motion : param.motions) {
        if (motion.start > frame) break;
        m = &motion;
    }
    if (!m) return param.desc->defaultValue;
    if (frame >= m->end) return m->to;
    return m->from + (m->to - m->from) * double(frame - m->start) / double(m->end - m->start);
}

double ParameterRunner::propertyAt(const Property& property, int64_t frame) const noexcept {
    if (property.kind == ParameterTargetKind::BusGain) {
        double db = property.baseDb;
        for (const Driver& d : property.drivers)
            db += d.curve->evaluate(valueAt(m_params[size_t(d.param)], frame));
        return std::clamp(db, kMinBusGainDb, kMaxBusGainDb);
    }
    const Driver& d = property.drivers.front();
    return d.curve->evaluate(valueAt(m_params[size_t(d.param)], frame));
}

Result<void> ParameterRunner::set(const std::string& id, double value, int64_t atFrame) {
    Result<int> index = find(id);
    if (!index) return std::move(index).error();
    Param& param = m_params[size_t(*index)];
    const SceneParameter& desc = *param.desc;
    if (!(value >= desc.minValue && value <= desc.maxValue))
        return makeError(ErrorCode::InvalidArgument, "game parameter '" + id + "': expected " +
                                                         nodes::formatNumber(desc.minValue) + " to " +
                                                         nodes::formatNumber(desc.maxValue) + ", found " +
                                                         nodes::formatNumber(value));
    // On the grid: a set never falls inside a segment already sent, so what is sent does not depend on
    // how the frames were split into blocks.
    const int64_t earliest = std::max(atFrame, m_dispatched);
    const int64_t frame = (earliest + kParameterGridFrames - 1) / kParameterGridFrames * kParameterGridFrames;
    const double from = valueAt(param, frame);
    std::erase_if(param.motions, [&](const Motion& m) { return m.start >= frame; });
    int64_t frames = 0;
    if (desc.seekPerSecond > 0.0)
        frames = int64_t(std::ceil(std::fabs(value - from) / desc.seekPerSecond * double(m_sampleRate)));
    param.motions.push_back(Motion{frame, frame + frames, from, value});
    param.target = value;
    for (const int k : m_propertiesOf[size_t(*index)]) {
        Property& p = m_properties[size_t(k)];
        if (p.next > p.until) { // idle: start at the set's frame
            p.next = frame;
            p.until = frame + frames;
            p.fresh = true;
        } else {
            p.next = std::min(p.next, frame);
            p.until = std::max(p.until, frame + frames);
        }
    }
    return {};
}

Result<double> ParameterRunner::target(const std::string& id) const {
    Result<int> index = find(id);
    if (!index) return std::move(index).error();
    return m_params[size_t(*index)].target;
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
            default: // voice targets: VoiceParameterRunner
                break;
            }
        }
    }
    for (Property& p : m_properties) {
        while (p.next <= p.until && p.next < untilFrame) {
            const int64_t g0 = p.next;
            const int64_t g1 = g0 == p.until ? p.until + 1 : std::min(nextGridPoint(g0), p.until);
            switch (p.kind) {
            case ParameterTargetKind::BusGain:
                if (g0 == p.until) {
                    if (p.fresh) engine.setBusGain(p.bus, propertyAt(p, g0), g0, -1); // a step, smoothed
                } else {
                    engine.setBusGain(p.bus, propertyAt(p, g1), g0,
                                      g1 - g0); // per-sample ramp to the next point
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
                    p.extension->driveParameterTarget(p.extensionTarget, propertyAt(p, g1), g0, g1 - g0);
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
    m_dispatched = std::max(m_dispatched, untilFrame);
    // Motions wholly in the past are no longer needed, except the last of each parameter.
    for (Param& param : m_params)
        while (param.motions.size() > 1 && param.motions[1].start <= m_dispatched)
            param.motions.erase(param.motions.begin());
}

} // namespace segue
