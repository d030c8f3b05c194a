#pragma once
// What `segue render --timeline` draws, collected as the render goes: the music events of the event
// stream EventLog takes (cue starts and ends, transitions with their request and landing frames,
// stingers accepted and rejected, bars and beats), and after every block the voices playing and the
// music intensity. The waveform and the loudness per second are measured from the written file at the
// end (TimelinePicture.h).
//
// Threads: [control] only, between blocks (the offline driver's progress callback).

#include "EventLog.h"
#include "TimelinePicture.h"

#include <map>
#include <string>

namespace segue::cli {

class TimelineRecorder final : public EventObserver {
public:
    explicit TimelineRecorder(const LoadedScene& scene, std::string title);
    void musicEvent(const music::MusicEvent& e) override;
    // [control] After each block: the voices playing and the intensity at the rendered frame.
    void sample();
    // [control] Closes what is still open at `frames` and returns the data, waveform and loudness filled
    // from `audio`.
    TimelineData finish(const DecodedAudio& audio);

private:
    int categoryOf(const std::string& cue) const;

    const LoadedScene& m_scene;
    TimelineData m_data;
    std::map<std::string, int> m_cueCategory; // cue id -> index in m_data.categories
    int64_t m_blockStart = 0;
};

} // namespace segue::cli
