#pragma once
// `segue render --log FILE.jsonl`: every event the engine, the music engine and the banks report during an
// offline render, one JSON object a line, with its engine frame and time:
//   {"frame": 48000, "time_s": 1.0, "source": "engine", "type": "voice_started", "voice": 3}
// Sources and types (docs/cli.md#the-event-log):
//   engine  voice_started, voice_ended, voice_stolen, voice_rejected, queue_overflow, stream_starved,
//           plugin_fault                                       (Engine::takeEvents)
//   music   beat, bar, cue_start, cue_end, marker, transition_scheduled, transition_performed,
//           stinger_scheduled, stinger_played, stinger_rejected, category_changed, stopped
//                                                              (MusicEngine::takeEvents)
//   banks   bank_play (each sound a bank started)              (BankPlayer::plays)
//           bank_drop (triggers dropped since the last block)  (BankPlayer::stats deltas)
// Lines come in the order the render reports them, block by block; inside a block they are sorted by
// frame. Scheduled music events carry the frame they will happen at and the frame they were decided at
// (request_frame); bank drops carry the end frame of the block in which they were counted (the bank
// player counts drops, it does not log them).
//
// The same stream feeds observers (`segue render --timeline` draws it): each engine and music event is
// handed to them as it is taken, before it is written; an EventLog opened without a file only observes.
//
// Threads: [control] only, between blocks (the offline driver's progress callback).

#include "SceneSetup.h"

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace segue::music {
struct MusicEvent;
}

namespace segue::cli {

// [control] Sees every event an EventLog takes, in the order it takes them (engine, then music, per drain).
class EventObserver {
public:
    virtual ~EventObserver() = default;
    virtual void engineEvent(const EngineEvent&) {}
    virtual void musicEvent(const music::MusicEvent&) {}
};

class EventLog {
public:
    // [control] Opens `path` for writing (empty: no file, the events go to the observers only); nullptr
    // (after printing why, as "segue render: ...") on failure.
    static std::unique_ptr<EventLog> open(const std::string& path, const LoadedScene& scene);
    // [control] Hands every event taken from now on to `observer` too (it must outlive the log).
    void addObserver(EventObserver* observer) { m_observers.push_back(observer); }
    ~EventLog();
    EventLog(const EventLog&) = delete;
    EventLog& operator=(const EventLog&) = delete;

    // [control] Writes what was reported up to now: call after each block, and once at the end.
    void drain();
    // [control] Drains, flushes and closes; false (after printing why) when the file could not be written.
    bool close();
    int64_t linesWritten() const { return m_lines; }

private:
    EventLog(std::string path, std::FILE* file, const LoadedScene& scene);
    struct Line {
        int64_t frame;
        std::string json; // the object after "frame" and "time_s"
    };
    void drainEngine(std::vector<Line>& lines);
    void drainMusic(std::vector<Line>& lines);
    void drainBanks(std::vector<Line>& lines);

    std::string m_path;
    std::FILE* m_file;
    const LoadedScene& m_scene;
    int m_sampleRate;
    std::vector<std::string> m_busNames;           // by BusHandle value
    std::vector<std::vector<int64_t>> m_bankDrops; // per bank: cooldown, rate, rejected so far
    int64_t m_lines = 0;
    bool m_closed = false;
    std::vector<EventObserver*> m_observers;
};

} // namespace segue::cli
