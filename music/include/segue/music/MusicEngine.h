#pragma once
// MusicEngine: plays a Score through a segue::Engine, on the control thread, above the mixer. A discrete-
// event simulation over engine frames: every command it issues carries its target frame (never one in the
// past), so where a transition lands depends only on the score, the actions and the seed (one
// SeededRandom per engine), never on when advance() is called or on the block size.
//
// Map (music/src/, one room per concern; MusicEngine.cpp is the coordinator that owns the loop and script):
//   MusicClock.cpp             the clock a playing cue anchors at its entry frame, and its sync points
//   engine/CueTimeline.*       cue instances: stems turned into frame-stamped voices, what is queued next
//   engine/Succession.*        the next cue: containers, selectors, `pick` overrides, the commit point
//   engine/Transitions.*       transition rules, exit syncs, fades, entries, bridges, and the stop
//   engine/Stingers.*          stinger sync points, the boundary policy, cooldowns
//   engine/Stems.*             intensity ramps and the stem gains they drive
//   engine/MidiPlayer.*        MIDI stems: clips sent to instruments, notes released where a cue ends
//   engine/EventLog.*          MusicEvents, the bar/beat count, stats, RecordingMusicOutput
//   engine/MusicSetup.*        the score resolved against the scene's sounds and buses (immutable)
//
// Threads: [control] only; the Engine it drives does the audio. MusicOutput calls happen inside advance().

#include "segue/core/Engine.h"
#include "segue/core/Error.h"
#include "segue/music/Score.h"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace segue::music {

// Where commands go: an Engine (EngineMusicOutput) or nowhere (simulation, reports, tests).
class MusicOutput {
public:
    virtual ~MusicOutput() = default;
    // [control]
    virtual VoiceHandle play(SoundHandle sound, const PlayParams& params) = 0;
    virtual void stop(VoiceHandle voice, const Fade& fadeOut, int64_t atFrame) = 0;
    virtual void setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame, int64_t rampFrames) = 0;
    // A MIDI 1.0 message to insert `insert` of `bus` (an instrument node) at engine frame `atFrame`.
    virtual void sendMidi(BusHandle bus, int insert, const uint8_t (&message)[3], int64_t atFrame) {
        (void)bus, (void)insert, (void)message, (void)atFrame;
    }
};

class EngineMusicOutput final : public MusicOutput {
public:
    explicit EngineMusicOutput(Engine& engine) : m_engine(engine) {}
    VoiceHandle play(SoundHandle sound, const PlayParams& params) override {
        return m_engine.play(sound, params);
    }
    void stop(VoiceHandle voice, const Fade& fadeOut, int64_t atFrame) override {
        m_engine.stop(voice, fadeOut, atFrame);
    }
    void setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame, int64_t rampFrames) override {
        m_engine.setVoiceGain(voice, gainDb, atFrame, rampFrames);
    }
    void sendMidi(BusHandle bus, int insert, const uint8_t (&message)[3], int64_t atFrame) override {
        m_engine.sendMidi(bus, insert, message, atFrame);
    }

private:
    Engine& m_engine;
};

// Records every command (tests, reports); returns fresh handles.
class RecordingMusicOutput final : public MusicOutput {
public:
    enum class Kind : uint8_t { Play, Stop, Gain };
    struct Command {
        Kind kind;
        VoiceHandle voice;
        SoundHandle sound;
        int64_t frame;  // Play: startFrame; Stop/Gain: atFrame
        int64_t frames; // Play: offsetFrames; Stop: fade frames; Gain: ramp frames
        double gainDb;
        FadeCurve curve;
    };
    explicit RecordingMusicOutput(bool keep = true) : m_keep(keep) {}
    VoiceHandle play(SoundHandle sound, const PlayParams& p) override;
    void stop(VoiceHandle voice, const Fade& fade, int64_t atFrame) override;
    void setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame, int64_t rampFrames) override;
    void sendMidi(BusHandle bus, int insert, const uint8_t (&message)[3], int64_t atFrame) override;
    struct MidiCommand {
        int64_t frame;
        BusHandle bus;
        int insert;
        uint8_t bytes[3];
    };
    std::vector<Command> commands;
    std::vector<MidiCommand> midi; // MIDI messages, in the order sent (counted in `count` too)
    int64_t count = 0;

private:
    bool m_keep;
    uint32_t m_next = 1;
};

// What the engine knows about a scene sound.
struct MusicSound {
    SoundHandle handle{};
    int sampleRate = 48000;
    int64_t frames = 0;
};

enum class MusicEventType : uint8_t {
    Beat,
    Bar,
    CueStart,
    CueEnd, // the cue stopped being current (its tail may still sound)
    Marker,
    TransitionScheduled,
    TransitionPerformed,
    StingerScheduled,
    StingerPlayed,
    StingerRejected,
    CategoryChanged,
    Stopped,
};
const char* toString(MusicEventType type) noexcept;

// Why a stinger trigger was rejected (MusicEvent::name of a StingerRejected event).
inline constexpr const char* kStingerPending = "pending";   // a play of it is pending on the same sync frame
inline constexpr const char* kStingerCooldown = "cooldown"; // within cooldown_s of its previous sync point

struct MusicEvent {
    MusicEventType type = MusicEventType::Beat;
    int64_t frame = 0; // engine frame it happens at (for Scheduled events: the frame it will happen at)
    int64_t requestFrame = 0; // the frame the decision was taken
    std::string cue;          // cue (or stinger) id; for transitions the destination
    std::string from;         // transitions: the cue left
    std::string name;         // marker name, category; StingerRejected: the reason (kStingerPending, ...)
    int64_t bar = 0;          // music bar, 1-based, counted since the music started
    int beat = 0;             // 1-based beat in the bar
};

struct MusicEngineConfig {
    int sampleRate = 48000;
    uint64_t seed = 0;
    double lookaheadSeconds = 0.2;  // commit margin before a natural cue end
    bool beatEvents = true;         // Beat and Bar events (off for long simulations)
    size_t eventCapacity = 1 << 16; // events kept until takeEvents(); more are counted and dropped
};

// One pick of a container (for the repetition report).
struct PickRecord {
    int container;
    int child; // index into the container's children
    int64_t frame;
};

struct MusicStats {
    int64_t cuesStarted = 0;
    int64_t transitions = 0;
    int64_t stingersPlayed = 0;
    int64_t stingersRejected = 0;
    int64_t eventsDropped = 0;
    int64_t commands = 0;
    int64_t midiMessages = 0; // MIDI messages sent to instruments (MIDI stems)
    int64_t midiNotesCut = 0; // notes released early (a transition, a stop, the end of a cue)
};

class MusicEngine {
public:
    // [control] `sounds` by scene id, `buses` by scene id ("master" included).
    static Result<std::unique_ptr<MusicEngine>> create(std::shared_ptr<const Score> score,
                                                       const MusicEngineConfig& config,
                                                       std::map<std::string, MusicSound> sounds,
                                                       std::map<std::string, BusHandle> buses,
                                                       MusicOutput& output);
    ~MusicEngine();
    MusicEngine(const MusicEngine&) = delete;
    MusicEngine& operator=(const MusicEngine&) = delete;

    // ---- game actions [control]. atFrame -1 = now (the frame advance() last reached). ----------------
    void setCategory(const std::string& category, int64_t atFrame = -1);
    void setIntensity(double intensity, int64_t atFrame = -1,
                      int64_t rampFrames = 0); // value, when, how long
    void triggerStinger(const std::string& stinger, int64_t atFrame = -1);
    void stop(const MusicFade& fade, ExitSync sync = ExitSync::Immediate, int64_t atFrame = -1);
    // The next cue chosen is this one (whatever the containers would pick).
    void overrideNextPick(const std::string& cue, int64_t atFrame = -1);
    // Replaces the script (actions with frames; bar:beat ones resolve as the music plays).
    void setScript(std::vector<ScriptAction> script);

    // [control] Runs the music up to `untilFrame` (exclusive), issuing commands with their frames.
    void advance(int64_t untilFrame);
    std::vector<MusicEvent> takeEvents();
    // True after a stop (or with nothing to play) once its fades are over and no script action remains.
    bool finished() const;

    // ---- the music clock, for banks and the game [control] ------------------------------------------
    int64_t now() const;
    // First beat / bar line / grid line of the current cue at or after `frame` (frame itself when silent).
    int64_t nextBeatFrame(int64_t frame) const;
    int64_t nextBarFrame(int64_t frame) const;
    int64_t nextGridFrame(int64_t frame) const;
    std::string currentKey() const;
    std::string currentCue() const;
    std::string currentCategory() const;
    double intensityAt(int64_t frame) const;
    const MusicClock* currentClock() const;
    // Music bars begun since the music first started (what a script's "at": "bar:beat" counts).
    int64_t musicBars() const;

    const Score& score() const;
    MusicStats stats() const;
    // Every container pick so far (when enabled), for reports.
    void recordPicks(bool enabled);
    const std::vector<PickRecord>& picks() const;

    struct Impl;

private:
    explicit MusicEngine(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace segue::music
