#include "scene/VoiceParameterRunner.h"

#include "nodes/BuiltinNodes.h"

#include <algorithm>
#include <cmath>

namespace segue {

namespace {
// What each property's sum (the voice's own value plus every driver's offset) is clamped to.
constexpr double kLow[] = {-144.0, -48.0, -1.0, 0.0, 0.0};
constexpr double kHigh[] = {24.0, 48.0, 1.0, 1.0, 1.0};
constexpr int kOcclusion = 3, kObstruction = 4;

int propertyIndex(ParameterTargetKind kind) {
    switch (kind) {
    case ParameterTargetKind::VoiceGain:
        return 0;
    case ParameterTargetKind::VoicePitch:
        return 1;
    case ParameterTargetKind::VoicePan:
        return 2;
    case ParameterTargetKind::VoiceOcclusion:
        return kOcclusion;
    default:
        return kObstruction;
    }
}

// The play's own value of each property (a 2D voice: no occlusion).
std::array<double, 5> playValues(const PlayParams& play) {
    return {play.gainDb, play.pitchSemitones, play.pan, play.spatial ? play.spatial->occlusion : 0.0,
            play.spatial ? play.spatial->obstruction : 0.0};
}

int64_t nextGridPoint(int64_t frame) {
    return (frame / kParameterGridFrames + 1) * kParameterGridFrames;
}

std::string joined(const std::vector<std::string>& ids) {
    std::string text;
    for (const std::string& id : ids)
        text += (text.empty() ? "" : ", ") + id;
    return text;
}
} // namespace

VoiceParameterRunner::VoiceParameterRunner(const SceneDesc& scene) : m_sampleRate(scene.sampleRate) {
    for (const SceneParameter& p : scene.parameters) {
        if (p.scope != ParameterScope::Voice) continue;
        m_ids.push_back(p.id);
        for (const SceneParameterTarget& t : p.targets) {
            auto sound = std::find_if(m_sounds.begin(), m_sounds.end(),
                                      [&](const SoundParameters& s) { return s.sound == t.sound; });
            if (sound == m_sounds.end()) {
                m_sounds.push_back(SoundParameters{t.sound, {}, {}});
                sound = m_sounds.end() - 1;
            }
            auto param = std::find(sound->params.begin(), sound->params.end(), &p);
            if (param == sound->params.end()) {
                sound->params.push_back(&p);
                param = sound->params.end() - 1;
            }
            sound->drivers[size_t(propertyIndex(t.kind))].push_back(
                Driver{int(param - sound->params.begin()), &t.curve});
        }
    }
}

bool VoiceParameterRunner::declares(const std::string& id) const {
    return std::find(m_ids.begin(), m_ids.end(), id) != m_ids.end();
}

const VoiceParameterRunner::SoundParameters* VoiceParameterRunner::findSound(const std::string& sound) const {
    for (const SoundParameters& s : m_sounds)
        if (s.sound == sound) return &s;
    return nullptr;
}

bool VoiceParameterRunner::hasParameters(const std::string& sound) const {
    return findSound(sound) != nullptr;
}

PlayParams VoiceParameterRunner::startParams(const std::string& sound, const PlayParams& play) const {
    const SoundParameters* s = findSound(sound);
    if (!s) return play;
    const std::array<double, kProperties> base = playValues(play);
    double value[kProperties];
    for (int k = 0; k < kProperties; ++k) {
        double sum = base[k];
        for (const Driver& d : s->drivers[size_t(k)])
            sum += d.curve->evaluate(s->params[size_t(d.param)]->defaultValue);
        value[k] = s->drivers[size_t(k)].empty() ? base[k] : std::clamp(sum, kLow[k], kHigh[k]);
    }
    PlayParams adjusted = play;
    adjusted.gainDb = value[0];
    adjusted.pitchSemitones = value[1];
    adjusted.pan = value[2];
    if (adjusted.spatial) {
        adjusted.spatial->occlusion = value[kOcclusion];
        adjusted.spatial->obstruction = value[kObstruction];
    }
    return adjusted;
}

void VoiceParameterRunner::track(VoiceHandle voice, const std::string& sound, const PlayParams& play,
                                 int64_t startFrame) {
    const SoundParameters* s = findSound(sound);
    if (!s || !voice.valid()) return;
    Voice v;
    v.handle = voice;
    v.sound = int(s - m_sounds.data());
    v.startFrame = std::max<int64_t>(0, startFrame);
    v.base = playValues(play);
    v.params.resize(s->params.size());
    for (size_t i = 0; i < s->params.size(); ++i)
        v.params[i].target = s->params[i]->defaultValue;
    m_voices[voice.id] = std::move(v);
}

double VoiceParameterRunner::valueAt(const SceneParameter& desc, const ParamState& param, int64_t frame,
                                     bool before) const noexcept {
    return motion::valueAt(param.motions, desc.defaultValue, frame, before);
}

double VoiceParameterRunner::propertyAt(const Voice& voice, int property, int64_t frame,
                                        bool before) const noexcept {
    const SoundParameters& s = m_sounds[size_t(voice.sound)];
    double sum = voice.base[size_t(property)];
    for (const Driver& d : s.drivers[size_t(property)])
        sum += d.curve->evaluate(
            valueAt(*s.params[size_t(d.param)], voice.params[size_t(d.param)], frame, before));
    return std::clamp(sum, kLow[property], kHigh[property]);
}

Result<void> VoiceParameterRunner::set(VoiceHandle voice, const std::string& id, double value,
                                       int64_t atFrame) {
    const auto found = m_voices.find(voice.id);
    if (found == m_voices.end())
        return makeError(
            ErrorCode::NotFound, "voice " + std::to_string(voice.id) +
                                     " has no voice parameters (the scene's voice parameters "
                                     "drive voices of: " +
                                     [&] {
                                         std::vector<std::string> sounds;
                                         for (const SoundParameters& s : m_sounds)
                                             sounds.push_back(s.sound);
                                         return joined(sounds);
                                     }() +
                                     ")");
    Voice& v = found->second;
    const SoundParameters& s = m_sounds[size_t(v.sound)];
    std::vector<std::string> ids;
    int index = -1;
    for (size_t i = 0; i < s.params.size(); ++i) {
        ids.push_back(s.params[i]->id);
        if (s.params[i]->id == id) index = int(i);
    }
    if (index < 0)
        return makeError(ErrorCode::NotFound, "no voice parameter '" + id + "' on voice " +
                                                  std::to_string(voice.id) + " (sound '" + s.sound +
                                                  "' has: " + joined(ids) + ")");
    const SceneParameter& desc = *s.params[size_t(index)];
    if (!(value >= desc.minValue && value <= desc.maxValue))
        return makeError(ErrorCode::InvalidArgument, "voice parameter '" + id + "': expected " +
                                                         nodes::formatNumber(desc.minValue) + " to " +
                                                         nodes::formatNumber(desc.maxValue) + ", found " +
                                                         nodes::formatNumber(value));
    // On the grid, never inside a segment already sent and never before the voice starts.
    const int64_t frame = motion::startFrame(atFrame, std::max(m_dispatched, v.startFrame));
    ParamState& param = v.params[size_t(index)];
    const int64_t frames =
        motion::retarget(param.motions, desc.defaultValue, frame, value, desc.seekPerSecond, m_sampleRate);
    param.target = value;
    for (int k = 0; k < kProperties; ++k) {
        const auto& drivers = s.drivers[size_t(k)];
        if (std::none_of(drivers.begin(), drivers.end(), [&](const Driver& d) { return d.param == index; }))
            continue;
        PropertyState& p = v.properties[size_t(k)];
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

Result<double> VoiceParameterRunner::target(VoiceHandle voice, const std::string& id) const {
    const auto found = m_voices.find(voice.id);
    if (found == m_voices.end())
        return makeError(ErrorCode::NotFound,
                         "voice " + std::to_string(voice.id) + " has no voice parameters");
    const Voice& v = found->second;
    const SoundParameters& s = m_sounds[size_t(v.sound)];
    std::vector<std::string> ids;
    for (size_t i = 0; i < s.params.size(); ++i) {
        if (s.params[i]->id == id) return v.params[i].target;
        ids.push_back(s.params[i]->id);
    }
    return makeError(ErrorCode::NotFound, "no voice parameter '" + id + "' on voice " +
                                              std::to_string(voice.id) + " (sound '" + s.sound +
                                              "' has: " + joined(ids) + ")");
}

bool VoiceParameterRunner::idle() const noexcept {
    for (const auto& [id, v] : m_voices)
        for (const PropertyState& p : v.properties)
            if (p.next <= p.until) return false;
    return true;
}

void VoiceParameterRunner::send(Engine& engine, const Voice& voice, int property, int64_t frame,
                                int64_t valueFrame, bool before, int64_t rampFrames) const {
    const double value = propertyAt(voice, property, valueFrame, before);
    switch (property) {
    case 0:
        engine.setVoiceGain(voice.handle, value, frame, rampFrames);
        break;
    case 1:
        engine.setVoicePitch(voice.handle, value, frame, rampFrames);
        break;
    case 2:
        engine.setVoicePan(voice.handle, value, frame, rampFrames);
        break;
    default: // occlusion and obstruction move together (a 2D voice refuses them: nothing to occlude)
        (void)engine.setVoiceOcclusion(voice.handle, propertyAt(voice, kOcclusion, valueFrame, before),
                                       propertyAt(voice, kObstruction, valueFrame, before), frame,
                                       rampFrames);
        break;
    }
}

void VoiceParameterRunner::dispatch(Engine& engine, int64_t untilFrame) {
    std::erase_if(m_voices, [&](const auto& entry) { return !engine.voiceLive(entry.second.handle); });
    for (auto& [id, v] : m_voices) {
        for (int k = 0; k < kProperties; ++k) {
            PropertyState& p = v.properties[size_t(k)];
            while (p.next <= p.until && p.next < untilFrame) {
                const int64_t g0 = p.next;
                const int64_t g1 = g0 == p.until ? p.until + 1 : std::min(nextGridPoint(g0), p.until);
                if (g0 == p.until) {
                    if (p.fresh) send(engine, v, k, g0, g0, false, -1); // a step, smoothed
                } else {
                    // A per-sample ramp to the value just before the next point (a jump set there starts
                    // there, whichever block the set came in).
                    send(engine, v, k, g0, g1, true, g1 - g0);
                }
                p.fresh = false;
                p.next = g1;
            }
        }
        // Motions wholly in the past are no longer needed, except the last of each parameter.
        for (ParamState& param : v.params)
            motion::forget(param.motions, untilFrame);
    }
    m_dispatched = std::max(m_dispatched, untilFrame);
}

} // namespace segue
