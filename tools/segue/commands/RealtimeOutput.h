#pragma once
// The real-time output of `segue play` and `segue monitor`: PortAudio on a device, or the null output (a
// thread paced by the clock, for machines without sound hardware), started after the first events were
// sent and their streams primed.
//
// Threads: [control]; the output's callback or thread is [audio].

#include "SceneSetup.h"

#include "segue/core/Drivers.h"

#include <memory>
#include <string>

namespace segue::cli {

struct RealtimeOptions {
    bool null = false; // the null output instead of a device
    std::string device;
    double latencySeconds = 0.0;
    int framesPerBuffer = 0;
    int blockFrames = 512;
    int64_t lookaheadFrames = 0; // the first events are sent this far ahead before the output starts
};

// [control] The scene of a real-time command: checks --block-size (1..8192; status 2), quiets ALSA's and
// JACK's messages unless `verbose`, and loads the scene in real-time mode (status 3 on failure). nullptr
// after printing why, with `status` set.
std::unique_ptr<LoadedScene> loadRealtimeScene(const std::string& path, const std::string& eventsPath,
                                               int blockFrames, bool verbose, const char* command,
                                               int& status);

class RealtimeOutput {
public:
    // [control] Sends the timeline's first events, primes their streams and starts the output; prints
    // "playing ..." to stdout, or the reason to stderr ("segue <command>: ...") and returns nullptr.
    static std::unique_ptr<RealtimeOutput> start(LoadedScene& scene, const std::string& scenePath,
                                                 const RealtimeOptions& options, const char* command);
    ~RealtimeOutput(); // stops the output
    int64_t underruns() const { return m_device ? m_device->underruns() : 0; }
    void stop(); // [control] stops it now (its destructor does too)

private:
    RealtimeOutput() = default;
    std::unique_ptr<PortAudioOutput> m_device;
    std::unique_ptr<NullOutput> m_null;
};

} // namespace segue::cli
