// MonitorState.h: the monitor's JSON.
#include "MonitorState.h"

#include "segue/music/MusicEngine.h"
#include "segue/music/MusicScene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace segue::cli {

namespace {

double dbfs(float linear) {
    return linear > 0.0f ? std::max(-120.0, 20.0 * std::log10(double(linear))) : -120.0;
}

std::string eventText(const music::MusicEvent& e) {
    using T = music::MusicEventType;
    switch (e.type) {
    case T::Beat:
    case T::Bar:
        return std::to_string(e.bar) + ":" + std::to_string(e.type == T::Bar ? 1 : e.beat);
    case T::TransitionScheduled:
    case T::TransitionPerformed:
        return e.from + " -> " + e.cue;
    case T::StingerRejected:
        return e.cue + " (" + e.name + ")";
    case T::CategoryChanged:
        return e.name;
    case T::Marker:
        return e.cue + ": " + e.name;
    default:
        return e.cue;
    }
}

} // namespace

MonitorState::MonitorState(const LoadedScene& scene, std::string scenePath)
    : m_scene(scene), m_scenePath(std::move(scenePath)) {
    const BusHandle master = scene.engine->masterBus();
    m_buses.emplace_back("master", master);
    for (const auto& [name, bus] : scene.instance.buses)
        if (bus.id != master.id) m_buses.emplace_back(name, bus);
    if (const music::MusicEngine* m = music::findMusicEngine(scene.instance)) {
        m_category = m->currentCategory();
        m_cue = m->currentCue();
    }
}

void MonitorState::update() {
    Engine& engine = *m_scene.engine;
    const int rate = engine.config().sampleRate;
    for (const EngineEvent& e : engine.takeEvents()) {
        if (e.type != EngineEventType::PluginFault) continue;
        std::string bus = std::to_string(e.bus.id);
        for (const auto& [name, handle] : m_buses)
            if (handle.id == e.bus.id) bus = name;
        m_faults.push_back({double(e.frame) / rate, bus, e.insert});
    }
    if (music::MusicEngine* m = music::findMusicEngine(m_scene.instance)) {
        for (const music::MusicEvent& e : m->takeEvents())
            m_pending.push_back({e.frame, music::toString(e.type), eventText(e)});
        std::stable_sort(m_pending.begin(), m_pending.end(),
                         [](const Event& a, const Event& b) { return a.frame < b.frame; });
    }
    const int64_t now = engine.renderedFrames();
    size_t heard = 0;
    for (; heard < m_pending.size() && m_pending[heard].frame <= now; ++heard) {
        const Event& e = m_pending[heard];
        if (e.type == "cue_start") m_cue = e.text;
        if (e.type == "category_changed") m_category = e.text;
        if (e.type == "bar" || e.type == "beat") {
            const size_t colon = e.text.find(':');
            m_bar = std::stoll(e.text.substr(0, colon));
            m_beat = std::stoi(e.text.substr(colon + 1));
        }
        m_recent.push_back(e);
        if (m_recent.size() > kRecentEvents) m_recent.pop_front();
    }
    m_pending.erase(m_pending.begin(), m_pending.begin() + std::ptrdiff_t(heard));
}

std::string MonitorState::json(int64_t underruns) const {
    const Engine& engine = *m_scene.engine;
    const int rate = engine.config().sampleRate;
    const EngineStats stats = engine.stats();
    nlohmann::json buses = nlohmann::json::array();
    for (const auto& [name, handle] : m_buses) {
        const BusMeter meter = engine.busMeter(handle);
        buses.push_back({{"name", name},
                         {"peak", meter.peak},
                         {"rms", meter.rms},
                         {"peak_dbfs", dbfs(meter.peak)},
                         {"rms_dbfs", dbfs(meter.rms)}});
    }
    nlohmann::json events = nlohmann::json::array();
    for (const Event& e : m_recent)
        events.push_back(
            {{"frame", e.frame}, {"time_s", double(e.frame) / rate}, {"type", e.type}, {"text", e.text}});
    nlohmann::json faults = nlohmann::json::array();
    for (const Fault& f : m_faults)
        faults.push_back({{"time_s", f.timeSeconds}, {"bus", f.bus}, {"insert", f.insert}});
    nlohmann::json j = {{"time_s", double(stats.renderedFrames) / rate},
                        {"frame", stats.renderedFrames},
                        {"sample_rate", rate},
                        {"scene", m_scenePath},
                        {"voices",
                         {{"real", std::max(0, stats.activeVoices - stats.virtualVoices)},
                          {"virtual", stats.virtualVoices},
                          {"peak", stats.peakVoices},
                          {"started", stats.voicesStarted},
                          {"stolen", stats.voicesStolen}}},
                        {"buses", buses},
                        {"events", events},
                        {"faults", faults},
                        {"underruns", underruns},
                        {"starved_frames", stats.streamStarvedFrames}};
    if (const music::MusicEngine* m = music::findMusicEngine(m_scene.instance))
        j["music"] = {{"category", m_category},
                      {"cue", m_cue},
                      {"bar", m_bar},
                      {"beat", m_beat},
                      {"intensity", m->intensityAt(stats.renderedFrames)}};
    return j.dump();
}

} // namespace segue::cli
