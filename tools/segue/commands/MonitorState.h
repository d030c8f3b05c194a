#pragma once
// What `segue monitor` shows, as the JSON its page polls (/state.json): the engine's counters and bus
// meters (Engine::stats() and Engine::busMeter(): atomics the audio thread stores after every block, read
// without a lock), the music as it is heard (category, cue, bar:beat, intensity) and the recent music
// events and plug-in faults. The music engine decides ahead of the play position; its events are held
// until the output has rendered their frame, so the page shows what is heard, not what is planned.
//
//   {"time_s": 12.5, "frame": 600000, "sample_rate": 48000, "scene": "content/score.json",
//    "voices": {"real": 5, "virtual": 1, "peak": 9, "started": 40, "stolen": 0},
//    "buses": [{"name": "master", "peak": 0.41, "rms": 0.12, "peak_dbfs": -7.7, "rms_dbfs": -18.4}, ...],
//    "music": {"category": "explore", "cue": "explore-a", "bar": 7, "beat": 2, "intensity": 0.3},
//    "events": [{"frame": 576000, "time_s": 12.0, "type": "bar", "text": "7:1"}, ...],   (oldest first)
//    "faults": [{"time_s": 3.2, "bus": "fx", "insert": 0}], "underruns": 0, "starved_frames": 0}
//
// Threads: [control] only (the monitor's main loop); the HTTP threads get copies of json().

#include "SceneSetup.h"

#include <deque>
#include <string>
#include <vector>

namespace segue::cli {

class MonitorState {
public:
    static constexpr size_t kRecentEvents = 200;
    MonitorState(const LoadedScene& scene, std::string scenePath);
    // [control] Takes the engine's and the music's new events and moves those heard into the state.
    void update();
    // [control] The state as JSON text; `underruns` from the output.
    std::string json(int64_t underruns) const;

private:
    struct Event {
        int64_t frame;
        std::string type, text;
    };
    const LoadedScene& m_scene;
    std::string m_scenePath;
    std::vector<std::pair<std::string, BusHandle>> m_buses; // master first
    std::vector<Event> m_pending;                           // music events not heard yet, sorted by frame
    std::deque<Event> m_recent;                             // heard, oldest first
    struct Fault {
        double timeSeconds;
        std::string bus;
        int insert;
    };
    std::vector<Fault> m_faults;
    std::string m_category, m_cue;
    int64_t m_bar = 0;
    int m_beat = 0;
};

} // namespace segue::cli
