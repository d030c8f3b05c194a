#pragma once
// Engine: the mixer graph of Segue.
//
// Aims:
//   - Voices play sounds (decoded in memory, or streamed from disk) through an interpolator into buses;
//     buses form a tree into the master, with sends and insert chains of Nodes.
//   - The control thread edits; the audio thread renders. They meet only in lock-free SPSC queues
//     (commands in, events out) and in one atomic pointer to the current immutable RenderPlan.
//   - Every command may carry a target engine frame. The audio thread splits its block at that frame, so a
//     command log renders identically offline and in real time, at any block size.
//
// Threads:
//   [control]  everything that is not marked otherwise: create, load, play, stop, set*, update, stats.
//              One control thread at a time.
//   [audio]    render().
//   [loader]   internal: decodes sounds, fills stream rings.
//
// Ownership: the Engine owns sounds, buses, nodes and plans. Plans are built and freed on the control
// thread; the audio thread only swaps pointers. Sounds and nodes live as long as some plan or voice uses
// them (freed on the control thread in update()).
//
// Backpressure (docs/architecture.md): nothing the control thread sends is lost without a word. At most
// commandQueueCapacity commands are in flight to the audio thread; more wait, in order, in an overflow
// list that update() drains. Only when that list is full too is a command dropped: the call returns
// false, stats().commandsDropped counts it and a QueueOverflow event says so. A command applied after
// its frame is counted (commandsLate) and reported (CommandsLate). The end of every voice reaches the
// control thread through a queue that cannot overflow (it has room for every voice id that is alive),
// so voices, streams and sounds are always released.

#include "segue/core/EngineConfig.h"
#include "segue/core/Error.h"
#include "segue/core/Node.h"
#include "segue/core/Spatial3D.h"
#include "segue/core/Types.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace segue {

struct LoadOptions {
    StreamMode stream = StreamMode::Auto;
};

struct SoundInfo {
    std::string path;
    int sampleRate = 0;
    int channels = 0;
    int64_t frames = 0;
    bool streamed = false;
};

struct BusDesc {
    std::string name;
    BusHandle parent{}; // empty = master
    double gainDb = 0.0;
    bool muted = false;
};

enum class SendTap : uint8_t { PostFader, PreFader };

// A ducking rule (docs/parameters.md#ducking-and-sidechain): `target` is turned down by up to depthDb
// while `source` is active, with a per-sample envelope (attack, hold, release in frames). The source is
// processed before the target in the render plan; a rule that would need a cycle is refused.
enum class DuckTrigger : uint8_t {
    Level,  // the source's post-fader signal: max over channels |x| >= thresholdDb, frame by frame
    Voices, // at least one voice (real or virtual) plays on the source bus or a bus below it
};
struct DuckRule {
    BusHandle target{};
    BusHandle source{};
    DuckTrigger trigger = DuckTrigger::Voices;
    double depthDb = -12.0;        // the gain when fully ducked: -96 .. 0
    double thresholdDb = -40.0;    // Level only: -120 .. 0
    int64_t attackFrames = 480;    // from 0 to depthDb, linear in dB; 0 = at once
    int64_t holdFrames = 0;        // the duck stays engaged this long after the trigger ends
    int64_t releaseFrames = 12000; // from depthDb back to 0, linear in dB; 0 = at once
};
struct DuckRuleHandle {
    uint32_t id = 0;
    bool valid() const { return id != 0; }
    friend bool operator==(DuckRuleHandle, DuckRuleHandle) = default;
};
constexpr int kMaxDuckRules = 64; // per engine

// What a play of a sound that is still loading does when the sound arrives after the frame asked for.
enum class LatePlay : uint8_t {
    Start,  // start when it arrives (a VoiceLate event says how late)
    Reject, // do not start (VoiceRejected, reason Late)
};

struct PlayParams {
    BusHandle bus{};    // empty = master
    VoiceGroup group{}; // empty = the engine's default group (setDefaultVoiceGroup), usually none
    double gainDb = 0.0;
    double pan = 0.0;            // -1 (left) .. +1 (right), equal power
    double pitchSemitones = 0.0; // combined with pitchRatio
    double pitchRatio = 1.0;
    LoopMode loop = LoopMode::Once;
    int64_t loopStartFrame = 0; // source frames
    int64_t loopEndFrame = -1;  // source frames, exclusive; -1 = end of sound
    int64_t offsetFrames = 0;   // source frame to start reading at
    int64_t startFrame = -1;    // engine frame to start at; -1 = at the next block
    Fade fadeIn{};
    int priority = 0; // larger survives stealing (and the real-voice budget) longer
    VirtualMode whenVirtual = VirtualMode::KeepTime;
    std::optional<InterpolationTier> interpolation; // default: EngineConfig::interpolation
    LatePlay whenLate = LatePlay::Start;            // the sound is still loading and arrives after startFrame
    // Set: a 3D voice (Spatial3D.h, docs/spatial.md). The source is mixed down to mono and panned over the
    // output's speakers from its position as the nearest enabled listener hears it; `pan` is not used.
    // Empty: a 2D voice, rendered exactly as without 3D sound.
    std::optional<Voice3D> spatial;
};

enum class EngineEventType : uint8_t {
    VoiceStarted,
    VoiceEnded,    // played to its end or stopped (`reason` says which)
    VoiceStolen,   // taken for another voice (it fades out and then ends)
    VoiceRejected, // never started (`reason` says why)
    QueueOverflow, // `count` commands (or events) were dropped: the overflow list (or event backlog) was full
    StreamStarved, // `count` frames of a stream played as silence
    PluginFault,   // insert `insert` of `bus` returned ProcessStatus::Faulted and is bypassed from now on
    CommandsLate,  // `count` commands were applied after their frame (at `frame`, the block they met)
    VoiceLate,     // the voice's sound arrived after its start frame: it started `count` frames late
};

// Why a voice ended or was rejected.
enum class VoiceEndReason : uint8_t {
    None,
    Finished,      // played to its end
    Stopped,       // stop(), stopAll(), or a stolen voice's fade ended
    GroupStopped,  // stopGroup() (a scene unloaded)
    Virtual,       // turned virtual with VirtualMode::Stop
    BusDestroyed,  // its bus was destroyed while it played
    NoSlot,        // rejected: every slot plays (StealPolicy::Reject) or fades out
    LoadFailed,    // rejected: its sound could not be loaded
    Late,          // rejected: its sound arrived after its start frame (LatePlay::Reject)
    Cancelled,     // rejected: stopped, or its group stopped, before it started
    UnknownBus,    // rejected: its bus does not exist (destroyed before the voice started)
    TooManyVoices, // rejected: every voice id the engine can track is alive (see EngineUsage)
    Dropped,       // rejected: its start command was dropped (the overflow list was full)
};
const char* toString(VoiceEndReason reason) noexcept;

struct EngineEvent {
    EngineEventType type;
    VoiceHandle voice{};
    int64_t frame = 0; // engine frame it happened at
    int64_t count = 0;
    BusHandle bus{};                              // PluginFault
    int32_t insert = -1;                          // PluginFault: index in the bus's insert chain
    VoiceEndReason reason = VoiceEndReason::None; // VoiceEnded, VoiceRejected
};

enum class SoundState : uint8_t { Unknown, Loading, Ready, Failed };

struct BusMeter {
    float peak = 0.0f; // linear, largest |sample| of the last metered window (about 50 ms)
    float rms = 0.0f;  // linear, over the same window, all channels
};

struct EngineStats {
    int64_t renderedFrames = 0;
    int activeVoices = 0;
    int peakVoices = 0; // most voices playing at once
    int64_t voicesStarted = 0;
    int64_t voicesStolen = 0;
    int64_t voicesRejected = 0;
    int64_t commandsDropped = 0;  // overflow list full too (never blocks): each one reported
    int64_t commandsDeferred = 0; // waited in the overflow list (the command queue was full)
    int64_t commandsLate = 0;     // applied after their frame
    int64_t eventsDropped = 0;    // informational events lost (queue or backlog full); voice ends never are
    int64_t streamStarvedFrames = 0;
    int64_t planSwaps = 0;
    int64_t faultyNodes = 0;        // inserts that reported ProcessStatus::Faulted and are bypassed
    int virtualVoices = 0;          // voices playing virtually now
    int64_t virtualVoiceFrames = 0; // voice-frames advanced without mixing
};

// What is in use now, for soaks and leak checks: after a scene is unloaded and its fade has rendered,
// every figure returns to what it was before the scene was loaded.
struct EngineUsage {
    int liveVoiceIds = 0;     // voices the control thread tracks (waiting, playing or fading out)
    int maxLiveVoiceIds = 0;  // the most it can track: voice slots plus command queue capacity
    int deferredPlays = 0;    // plays waiting for their sound to load
    int buses = 0;            // buses alive, master included
    int busSlotsFree = 0;     // slots a new bus may take
    int streamsInUse = 0;     // stream slots open or closing
    int sounds = 0;           // sounds loaded or loading
    int nodes = 0;            // insert nodes in bus chains
    int commandsInFlight = 0; // sent and not yet applied by the audio thread
    int commandsWaiting = 0;  // in the overflow list
    int voiceGroups = 0;      // groups with live voices
};

// What an Engine allocated at creation, by part (bytes). Nothing grows while rendering.
struct MemoryFootprint {
    int64_t bytesPerVoiceSlot = 0; // voice state, id-map share and list entries of one slot
    int64_t voiceSlots = 0;        // voiceCapacity plus the reserve for stolen voices fading out
    int64_t voiceBytes = 0;
    int64_t busBytes = 0;     // buffers and state of every bus slot
    int64_t streamBytes = 0;  // ring buffers of every stream slot
    int64_t queueBytes = 0;   // command, pending and event queues
    int64_t scratchBytes = 0; // render scratch (windows, envelopes)
    int64_t soundBytes = 0;   // decoded in-memory sounds currently loaded
    int64_t total() const {
        return voiceBytes + busBytes + streamBytes + queueBytes + scratchBytes + soundBytes;
    }
};

class Engine {
public:
    // [control]
    static Result<std::unique_ptr<Engine>> create(const EngineConfig& config);
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;

    // [any] Immutable after create.
    const EngineConfig& config() const noexcept;

    // ---- sounds [control] -------------------------------------------------------------------------
    // Decodes (or opens for streaming) on the loader thread and waits for it: a convenience for tools
    // and scene loading; a game loop uses loadSoundAsync.
    Result<SoundHandle> loadSound(const std::string& path, const LoadOptions& options = {});
    // Starts loading and returns at once. play() of a sound still loading returns a handle at once too:
    // the voice starts when the sound arrives (on its frame if it arrives in time; else as
    // PlayParams::whenLate says), and is rejected if the load fails. Offline engines wait for the sound
    // before the block that needs it, so renders stay deterministic.
    SoundHandle loadSoundAsync(const std::string& path, const LoadOptions& options = {});
    // Never waits: Loading, Ready, Failed (the error in soundError), or Unknown.
    SoundState soundState(SoundHandle sound);
    std::optional<Error> soundError(SoundHandle sound) const;
    // Waits for one asynchronous load; returns its error if it failed.
    Result<void> waitForSound(SoundHandle sound);
    // Adopts frames made in memory (a stretched loop, a synthesised sound) as an in-memory sound, ready at
    // once: no file, no loader round trip. `interleaved` holds frames * channels finite samples (1 or 2
    // channels, 8..192 kHz, at least one frame); `name` stands in for the path in soundInfo() and messages.
    Result<SoundHandle> loadSoundFromMemory(std::vector<float> interleaved, int channels, int sampleRate,
                                            const std::string& name);
    Result<SoundInfo> soundInfo(SoundHandle sound) const;
    // Frees the sound once no voice plays it (plays still waiting for it are rejected).
    void unloadSound(SoundHandle sound);

    // ---- buses [control] --------------------------------------------------------------------------
    BusHandle masterBus() const noexcept;
    Result<BusHandle> createBus(const BusDesc& desc);
    Result<BusHandle> findBus(const std::string& name) const;
    // False for a destroyed bus (its handle is stale) and for handles never issued.
    bool busExists(BusHandle bus) const;
    // Removes a bus (not the master): its child buses move to its parent, sends to it are removed, and
    // voices still playing on it end (VoiceEnded, reason BusDestroyed): they never leak onto another bus.
    // The slot is reused by a later createBus under a new generation, so the old handle stays stale.
    Result<void> destroyBus(BusHandle bus);
    // Rejects a parent or send that would close a routing cycle.
    Result<void> setBusParent(BusHandle bus, BusHandle parent);
    // At most 16 sends per bus (CapacityExceeded). Changing an existing send's gain moves it with the
    // engine's smoothing from the next block (for a frame-exact ramp, setSendGain).
    Result<void> setSend(BusHandle from, BusHandle to, double gainDb, SendTap tap = SendTap::PostFader);
    Result<void> removeSend(BusHandle from, BusHandle to);
    // Replaces the insert chain. Nodes new to the engine are prepared here (allocation happens now, not on
    // the audio thread); a node already in some bus's chain is live on the audio thread and is kept as it
    // is, never prepared again. A node reporting more latency than EngineConfig::maxLatencySeconds is
    // refused. On any error the chain is unchanged.
    Result<void> setInserts(BusHandle bus, std::vector<std::shared_ptr<Node>> inserts);
    // Feeds insert `insertIndex` of `bus` a sidechain: the post-fader signal of `source` (the signal it
    // sends to its parent), delayed so it reaches the insert aligned with the insert's own input (latency
    // compensation). An empty `source` disconnects. InvalidArgument when the node takes no sidechain
    // (Node::sidechainChannels() == 0), the source is the bus itself, or the order would need a cycle.
    // A new insert chain (setInserts) starts with no sidechains.
    Result<void> setInsertSidechain(BusHandle bus, int insertIndex, BusHandle source);
    // Adds a ducking rule (see DuckRule); InvalidArgument names what is wrong (a range, a bus ducking
    // itself, a cycle), CapacityExceeded past kMaxDuckRules. A rule ends with its target or source bus.
    Result<DuckRuleHandle> addDuckRule(const DuckRule& rule);
    Result<void> removeDuckRule(DuckRuleHandle rule); // NotFound for a stale handle
    // The parameter `name` of insert `insertIndex` of `bus` (its id for setInsertParameter, unit, range and
    // default). NotFound names the parameters the insert has; InvalidArgument a stale bus or a bad index.
    Result<ParameterInfo> insertParameter(BusHandle bus, int insertIndex, const std::string& name) const;
    // The commands below return false only when the command was dropped (see Backpressure above).
    // Smoothed over gainSmoothingSeconds, or applied exactly at atFrame (>= 0) with a ramp of rampFrames.
    bool setBusGain(BusHandle bus, double gainDb, int64_t atFrame = -1, int64_t rampFrames = -1);
    // The level of the send from `from` to `to`, like setBusGain (per-sample ramp, exact frame); a no-op
    // when there is no such send.
    bool setSendGain(BusHandle from, BusHandle to, double gainDb, int64_t atFrame = -1,
                     int64_t rampFrames = -1);
    // [control] Whether `from` sends into `to`.
    bool hasSend(BusHandle from, BusHandle to) const;
    bool setBusMute(BusHandle bus, bool muted, int64_t atFrame = -1);
    bool setBusSolo(BusHandle bus, bool soloed, int64_t atFrame = -1);
    // Sets a parameter of insert `insertIndex` of `bus`, at a frame or at the next block.
    bool setInsertParameter(BusHandle bus, int insertIndex, uint32_t parameterId, double value,
                            int64_t atFrame = -1);
    // Sends a MIDI message to insert `insertIndex` of `bus`.
    bool sendMidi(BusHandle bus, int insertIndex, const uint8_t (&message)[3], int64_t atFrame = -1);
    BusMeter busMeter(BusHandle bus) const; // [any]
    // How many frames late every path reaches the output: the largest sum of insert latencies
    // (Node::latencyFrames()) along any path from a voice to the master, counting the master's own
    // inserts. The engine delays the shorter paths to match (latency compensation), so parallel paths
    // stay sample-aligned; this is the delay that is left. 0 when no insert reports latency.
    int outputLatencyFrames() const noexcept;

    // ---- voices [control] -------------------------------------------------------------------------
    // Returns an empty handle when the sound is unknown, unloading or failed, when the command is
    // dropped, or when every trackable voice id is alive (each counted in voicesRejected or
    // commandsDropped). Never waits, not even for a sound that is still loading.
    VoiceHandle play(SoundHandle sound, const PlayParams& params = {});
    bool stop(VoiceHandle voice, const Fade& fadeOut = {}, int64_t atFrame = -1);
    bool setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame = -1, int64_t rampFrames = -1);
    bool setVoicePan(VoiceHandle voice, double pan, int64_t atFrame = -1, int64_t rampFrames = -1);
    bool setVoicePitch(VoiceHandle voice, double semitones, int64_t atFrame = -1, int64_t rampFrames = -1);
    bool stopAll(const Fade& fadeOut = {}, int64_t atFrame = -1);
    // True from play() until the control thread learns that the voice ended (in update()).
    bool voiceLive(VoiceHandle voice) const;

    // ---- 3D voices and listeners [control] (Spatial3D.h, docs/spatial.md) --------------------------
    // Every call below checks its arguments: InvalidArgument names the one that is wrong (NaN, a zero or
    // parallel forward/up, a listener index outside 0 .. kMaxListeners - 1, a 2D voice); NotFound is a
    // voice that is not live; CapacityExceeded a command dropped (see Backpressure above). A voice that
    // ended after the control thread last heard from it takes the command as a harmless no-op.
    //
    // Motion: an update at frame F says "at F the emitter is at `position`, moving at `velocity`". From F
    // it moves in a straight line from where it was at F to where the update's motion puts it one update
    // interval later (the frames since its previous update, at most 0.25 s), and on at `velocity` from
    // there: a game that passes its velocities gets exactly the motion it describes, one that passes only
    // positions gets straight lines between them, one update late, and never a jump. `direction` (its
    // cone) changes at F.
    Result<void> setVoiceEmitter(VoiceHandle voice, const spatial::Vec3& position,
                                 const spatial::Vec3& velocity, const spatial::Vec3& direction,
                                 int64_t atFrame = -1);
    // Occlusion and obstruction (0 .. 1) move linearly from atFrame over smoothingFrames (-1: the engine's
    // gainSmoothingSeconds).
    Result<void> setVoiceOcclusion(VoiceHandle voice, double occlusion, double obstruction,
                                   int64_t atFrame = -1, int64_t smoothingFrames = -1);
    // Listener `index` (0 .. kMaxListeners - 1): its position and velocity move as an emitter's do;
    // `forward` and `up` (any length, not parallel) orient it from atFrame. Each 3D voice is heard by the
    // nearest enabled listener (distance now, between the emitter and each listener); it changes
    // listener only when another is more than 1% nearer, and does so with a dip of one grid interval out
    // and one in, never a click. With no listener enabled 3D voices are silent (and turn virtual).
    Result<void> setListener(int index, const spatial::Vec3& position, const spatial::Vec3& velocity,
                             const spatial::Vec3& forward, const spatial::Vec3& up, int64_t atFrame = -1);
    Result<void> enableListener(int index, int64_t atFrame = -1);
    Result<void> disableListener(int index, int64_t atFrame = -1);

    // ---- voice groups [control] -------------------------------------------------------------------
    VoiceGroup createVoiceGroup();
    // Stops the group's voices at atFrame (with the fade), cancels its starts that wait in the engine
    // for a later frame and its plays that wait for a sound; other groups are untouched.
    bool stopGroup(VoiceGroup group, const Fade& fadeOut = {}, int64_t atFrame = -1);
    // Live voices of the group (waiting, playing or fading out).
    int groupVoices(VoiceGroup group) const;
    // The group play() uses when PlayParams::group is empty; returns the previous one. A scene's timeline
    // sets its instance's group while it dispatches, so the music and bank modules need not know.
    VoiceGroup setDefaultVoiceGroup(VoiceGroup group);
    // While set, every explicit frame a command carries (atFrame, startFrame >= 0) counts from `origin`
    // rather than from frame 0; returns the previous origin. A scene's timeline sets its instance's origin
    // while it dispatches, so a level loaded at minute 10 starts its timeline, music and banks then.
    int64_t setFrameOrigin(int64_t origin);

    // ---- housekeeping [control] -------------------------------------------------------------------
    // Drains audio-thread events, frees retired plans, finished streams and unloaded sounds. Call it
    // regularly (every game frame); the other control calls call it too.
    void update();
    // Events since the last call (voice started/ended/stolen, overflows).
    std::vector<EngineEvent> takeEvents();
    EngineStats stats() const;
    EngineUsage usage() const;
    MemoryFootprint memoryFootprint() const;
    // True when no voice plays and no command waits: a render "until silence" may stop after tails.
    bool idle();
    // Frames rendered so far ([any]).
    int64_t renderedFrames() const noexcept;
    // Offline mode: blocks until every stream holds enough decoded audio for the next `frames` output
    // frames (or its end), and until the sounds of plays due in those frames have loaded. The offline
    // driver calls it before each block, so renders never starve and never start a voice late.
    void waitForStreams(int frames);

    // ---- rendering [audio] ------------------------------------------------------------------------
    // Renders `frames` (any count; split internally into blocks of at most blockFrames) interleaved
    // frames of outputChannels into `out`. Never allocates, locks or blocks.
    void render(float* out, int frames) noexcept;

    struct Impl;
    // Tests reach the internals through this (tests/core/engine).
    Impl& implForTesting() noexcept { return *m_impl; }

private:
    explicit Engine(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace segue
