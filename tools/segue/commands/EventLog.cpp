#include "EventLog.h"

#include "CliSupport.h"

#include "segue/music/MusicScene.h"
#include "segue/music/banks/Bank.h"
#include "segue/music/banks/BankPlayer.h"
#include "segue/music/banks/BankScene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace segue::cli {

namespace {

const char* engineEventName(EngineEventType type) {
    switch (type) {
    case EngineEventType::VoiceStarted:
        return "voice_started";
    case EngineEventType::VoiceEnded:
        return "voice_ended";
    case EngineEventType::VoiceStolen:
        return "voice_stolen";
    case EngineEventType::VoiceRejected:
        return "voice_rejected";
    case EngineEventType::QueueOverflow:
        return "queue_overflow";
    case EngineEventType::StreamStarved:
        return "stream_starved";
    case EngineEventType::PluginFault:
        return "plugin_fault";
    case EngineEventType::CommandsLate:
        return "commands_late";
    case EngineEventType::VoiceLate:
        return "voice_late";
    }
    return "unknown";
}

// The names of docs/music.md's "exit" values.
const char* exitSyncName(music::ExitSync sync) {
    switch (sync) {
    case music::ExitSync::Immediate:
        return "immediate";
    case music::ExitSync::NextGrid:
        return "next_grid";
    case music::ExitSync::NextBeat:
        return "next_beat";
    case music::ExitSync::NextBar:
        return "next_bar";
    case music::ExitSync::NextBars:
        return "next_bars";
    case music::ExitSync::NextMarker:
        return "next_marker";
    case music::ExitSync::NamedMarker:
        return "marker";
    case music::ExitSync::ExitMarker:
        return "exit_marker";
    case music::ExitSync::CueEnd:
        return "end";
    }
    return "unknown";
}

const char* partName(music::BankPart part) {
    switch (part) {
    case music::BankPart::OneShot:
        return "one_shot";
    case music::BankPart::Start:
        return "start";
    case music::BankPart::Loop:
        return "loop";
    case music::BankPart::Stop:
        return "stop";
    }
    return "unknown";
}

// The object's members without its braces, to follow "frame" and "time_s" on the line.
std::string members(const nlohmann::ordered_json& object) {
    const std::string text = object.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    return text.size() > 2 ? text.substr(1, text.size() - 2) : std::string();
}

} // namespace

std::unique_ptr<EventLog> EventLog::open(const std::string& path, const LoadedScene& scene) {
    std::FILE* file = path.empty() ? nullptr : std::fopen(path.c_str(), "wb");
    if (!path.empty() && !file) {
        fail(kExitRuntime, "render", "--log: cannot write %s: %s", path.c_str(), std::strerror(errno));
        return nullptr;
    }
    return std::unique_ptr<EventLog>(new EventLog(path, file, scene));
}

EventLog::EventLog(std::string path, std::FILE* file, const LoadedScene& scene)
    : m_path(std::move(path)), m_file(file), m_scene(scene), m_sampleRate(scene.desc.sampleRate) {
    if (music::BankPlayer* banks = music::findBankPlayer(scene.instance); banks && m_file)
        banks->setRecordPlays(true);
    for (const auto& [name, handle] : scene.instance.buses) {
        if (handle.id >= m_busNames.size()) m_busNames.resize(handle.id + 1);
        m_busNames[handle.id] = name;
    }
}

EventLog::~EventLog() {
    if (m_file) std::fclose(m_file);
}

void EventLog::drainEngine(std::vector<Line>& lines) {
    for (const EngineEvent& e : m_scene.engine->takeEvents()) {
        for (EventObserver* observer : m_observers)
            observer->engineEvent(e);
        if (!m_file) continue;
        nlohmann::ordered_json j = {{"source", "engine"}, {"type", engineEventName(e.type)}};
        if (e.voice.valid()) j["voice"] = e.voice.id;
        if (e.type == EngineEventType::QueueOverflow) j["commands"] = e.count;
        if (e.type == EngineEventType::StreamStarved) j["frames"] = e.count;
        if (e.type == EngineEventType::CommandsLate) j["commands"] = e.count;
        if (e.type == EngineEventType::VoiceLate) j["frames_late"] = e.count;
        if (e.type == EngineEventType::PluginFault) {
            j["bus"] = e.bus.id < m_busNames.size() ? m_busNames[e.bus.id] : std::to_string(e.bus.id);
            j["insert"] = e.insert;
        }
        lines.push_back({e.frame, members(j)});
    }
}

void EventLog::drainMusic(std::vector<Line>& lines) {
    music::MusicEngine* engine = music::findMusicEngine(m_scene.instance);
    if (!engine) return;
    const music::Score& score = engine->score();
    for (const music::MusicEvent& e : engine->takeEvents()) {
        for (EventObserver* observer : m_observers)
            observer->musicEvent(e);
        if (!m_file) continue;
        nlohmann::ordered_json j = {{"source", "music"}, {"type", music::toString(e.type)}};
        switch (e.type) {
        case music::MusicEventType::Beat:
        case music::MusicEventType::Bar:
            j["bar"] = e.bar;
            j["beat"] = e.beat;
            break;
        case music::MusicEventType::TransitionScheduled:
        case music::MusicEventType::TransitionPerformed: {
            j["from"] = e.from;
            j["to"] = e.cue;
            j["request_frame"] = e.requestFrame;
            if (!e.name.empty()) {
                j["rule"] = e.name;
                // The rule's exit sync: where the request was made to land.
                for (const music::TransitionRule& rule : score.transitions)
                    if (rule.pointer == e.name) j["sync"] = exitSyncName(rule.exit);
            }
            break;
        }
        case music::MusicEventType::StingerRejected: {
            j["stinger"] = e.cue;
            j["request_frame"] = e.requestFrame;
            j["reason"] = e.name; // "pending" or "cooldown" (docs/music.md, Stingers)
            for (const music::Stinger& s : score.stingers)
                if (s.id == e.cue) j["cooldown_s"] = s.cooldownSeconds;
            break;
        }
        case music::MusicEventType::StingerScheduled:
        case music::MusicEventType::StingerPlayed:
            j["stinger"] = e.cue;
            j["request_frame"] = e.requestFrame;
            break;
        case music::MusicEventType::Marker:
            j["cue"] = e.cue;
            j["marker"] = e.name;
            break;
        case music::MusicEventType::CategoryChanged:
            j["category"] = e.name;
            break;
        default:
            if (!e.cue.empty()) j["cue"] = e.cue;
            if (!e.name.empty()) j["name"] = e.name;
            break;
        }
        lines.push_back({e.frame, members(j)});
    }
}

void EventLog::drainBanks(std::vector<Line>& lines) {
    music::BankPlayer* banks = music::findBankPlayer(m_scene.instance);
    if (!banks || !m_file) return;
    const music::BankSet& set = banks->set();
    for (const music::BankPlay& p : banks->plays()) {
        const music::BankDesc& bank = set.banks[size_t(p.bank)];
        nlohmann::ordered_json j = {{"source", "banks"},        {"type", "bank_play"},
                                    {"bank", bank.id},          {"emitter", p.emitter},
                                    {"part", partName(p.part)}, {"request_frame", p.requestFrame}};
        if (p.variation >= 0) {
            j["variation"] = p.variation;
            j["sound"] = bank.variations[size_t(p.variation)].sound.id;
        }
        j["pitch_semitones"] = p.pitchSemitones;
        j["gain_db"] = p.gainDb;
        j["pan"] = p.pan;
        if (p.voice.valid()) j["voice"] = p.voice.id;
        lines.push_back({p.startFrame, members(j)});
    }
    banks->clearPlays();
    const int64_t now = m_scene.engine->renderedFrames();
    m_bankDrops.resize(set.banks.size(), std::vector<int64_t>(3, 0));
    for (size_t b = 0; b < set.banks.size(); ++b) {
        const music::BankStats& st = banks->stats(int(b));
        const int64_t counts[3] = {st.droppedCooldown, st.droppedRate, st.rejected};
        const char* reasons[3] = {"cooldown", "rate", "no_voice"};
        for (int r = 0; r < 3; ++r) {
            const int64_t added = counts[r] - m_bankDrops[b][size_t(r)];
            if (added <= 0) continue;
            m_bankDrops[b][size_t(r)] = counts[r];
            const nlohmann::ordered_json j = {{"source", "banks"},
                                              {"type", "bank_drop"},
                                              {"bank", set.banks[b].id},
                                              {"reason", reasons[r]},
                                              {"count", added}};
            lines.push_back({now, members(j)});
        }
    }
}

void EventLog::drain() {
    if (m_closed) return;
    std::vector<Line> lines;
    drainEngine(lines);
    drainMusic(lines);
    drainBanks(lines);
    std::stable_sort(lines.begin(), lines.end(),
                     [](const Line& a, const Line& b) { return a.frame < b.frame; });
    for (const Line& line : lines) {
        std::fprintf(m_file, "{\"frame\":%lld,\"time_s\":%.6f,%s}\n", (long long)line.frame,
                     double(line.frame) / m_sampleRate, line.json.c_str());
        ++m_lines;
    }
}

bool EventLog::close() {
    if (m_closed) return true;
    drain();
    m_closed = true;
    if (!m_file) return true;
    const bool ok = std::ferror(m_file) == 0;
    const bool closed = std::fclose(m_file) == 0;
    m_file = nullptr;
    if (ok && closed) return true;
    fail(kExitRuntime, "render", "--log: cannot write %s", m_path.c_str());
    return false;
}

} // namespace segue::cli
