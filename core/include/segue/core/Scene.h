#pragma once
// Scene files: a JSON description of sounds, buses, routing, effects and a timeline of events, for
// offline rendering and for `segue play`. The format is documented in docs/scene-format.md and carries
// a version number ("segue_scene": 1).
//
// Loading is all or nothing: parseScene either returns a complete SceneDesc or an Error whose message
// names the file, the JSON pointer (/events/3/gain_db), what was expected and what was found. Module
// sections (music, banks) are checked too, by the SceneSectionCheck their module registered.
// applyScene then builds it in an Engine; it checks and loads everything that can fail (sounds, nodes,
// names, capacity) before it creates the first bus, and unloads what it loaded if a check fails.
//
// Threads: [control].

#include "segue/core/Engine.h"
#include "segue/core/Error.h"
#include "segue/core/mix/Curve.h"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace segue {

constexpr int kSceneFormatVersion = 1;

struct SceneSound {
    std::string id;
    std::string path; // resolved against the scene file's folder
    StreamMode stream = StreamMode::Auto;
};

struct SceneSend {
    std::string to;
    double gainDb = 0.0;
    SendTap tap = SendTap::PostFader;
};

struct SceneInsert {
    std::string type;                     // a built-in node type ("filter", "delay", ...) or a registered one
    std::map<std::string, double> params; // parameter name -> plain value
    std::string json;                     // the insert object as written (for node types of modules)
    std::string sidechain;                // "sidechain": the bus whose post-fader signal it reads, or ""
    std::string sidechainPointer;         // its JSON pointer, for messages
};

struct SceneBus {
    std::string id;
    std::string parent = "master";
    double gainDb = 0.0;
    bool muted = false;
    bool soloed = false;
    std::vector<SceneSend> sends;
    std::vector<SceneInsert> inserts;
};

enum class SceneAction : uint8_t {
    Play,
    Stop,
    SetGain,
    SetPan,
    SetPitch,
    SetBusGain,
    SetBusMute,
    SetParam,
    Midi,
    SetParameter,  // a game parameter (SceneParameter): its target value, reached at its seek speed
    StartSnapshot, // a snapshot (SceneSnapshot) fades in; `param` is its id
    StopSnapshot,  // a snapshot fades out
    MoveEmitter,   // a 3D voice's position, velocity and direction (SceneEvent::spatial)
    SetListener,   // a listener's position, velocity, orientation and whether it is enabled
    SetOcclusion,  // a 3D voice's occlusion and obstruction, smoothed over rampFrames (-1: the engine's)
};

// The 3D part of a scene event (docs/spatial.md#scene-files).
struct SceneSpatialEvent {
    spatial::Vec3 position{}, velocity{}, direction{};        // MoveEmitter, SetListener (position, velocity)
    spatial::Vec3 forward{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0}; // SetListener
    bool velocityGiven = false; // MoveEmitter: false = derived from the voice's next move (or zero)
    int listener = 0;           // SetListener
    bool enabled = true;        // SetListener
    double occlusion = 0.0, obstruction = 0.0; // SetOcclusion
};

// How a `set param` event with a ramp moves from the value in effect to its value.
enum class ParamCurve : uint8_t {
    Linear,      // linear in the plain value
    Exponential, // linear in log(value) (frequencies); linear when either end is <= 0
    SCurve,      // raised cosine: slow at both ends
};

// The timeline sends a parameter ramp as parameter changes on a grid of this many absolute engine frames
// (plus the exact end), so a ramp renders the same at every block size; nodes smooth between the points.
constexpr int64_t kParamRampGridFrames = 32;
// Game parameters move their targets on this grid of scene frames: a bus gain ramps per sample from one
// grid point's value to the next; an insert parameter gets the value of each grid point at that frame.
constexpr int64_t kParameterGridFrames = 64;

struct SceneEvent {
    int64_t frame = 0; // engine frame, from "time_s" (rounded to the nearest frame) or "frame"
    SceneAction action = SceneAction::Play;
    std::string pointer; // JSON pointer of the event, for messages
    std::string sound;   // Play
    std::string voice;   // a name the later events refer to (Play defines it)
    std::string bus;     // Play target, SetBusGain/SetBusMute/SetParam target
    PlayParams play;     // Play (bus resolved by applyScene)
    double value = 0.0;  // SetGain dB, SetPan, SetPitch semitones, SetBusGain dB, SetBusMute 0/1, SetParam
    int insert = 0;      // SetParam
    std::string param;   // SetParam parameter name; SetParameter: the game parameter's id
    uint32_t parameterId = 0; // SetParam: the parameter's id, resolved from `param` at parse time
    int64_t rampFrames = -1;  // SetGain .. SetBusGain; SetParam: -1 = a step, else a ramp of this length
    Fade fade{};              // Stop
    ParamCurve curve = ParamCurve::Linear; // SetParam with a ramp
    double rampFromValue = 0.0;  // SetParam with a ramp: the value in effect at `frame` (set by the parser)
    uint8_t midi[3] = {0, 0, 0}; // Midi: status, data1, data2 (a "note" event gives a note-on and a note-off)
    SceneSpatialEvent spatial;   // MoveEmitter, SetListener, SetOcclusion
};

// A listener of the scene's "listeners" section: its state at the scene's first frame.
struct SceneListener {
    spatial::Vec3 position{}, velocity{};
    spatial::Vec3 forward{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0};
    bool enabled = true;
};

// An entry of the "attenuations" section: a reusable 3D description (everything of a Voice3D but where
// the voice is) that play events name with "spatial": {"attenuation": id, ...}.
struct SceneAttenuation {
    std::string id;
    Voice3D voice;
    std::string pointer;
};

// A game parameter (docs/parameters.md): a named value the game sets at engine frames, which drives
// targets through curves. Targets of one bus's gain add up (in dB, on the bus's own gain_db); an insert
// parameter or a bus's mute has one driver.
enum class ParameterTargetKind : uint8_t {
    BusGain,           // the curve gives an offset in dB, added to the bus's gain_db
    BusMute,           // muted while the curve gives >= 0.5
    InsertParameter,   // the curve gives the parameter's plain value
    SnapshotIntensity, // the curve gives a snapshot's intensity, clamped to 0..1
    SendGain,          // the curve gives an offset in dB, added to the send's gain_db (offsets add up)
    // Per-voice targets (ParameterScope::Voice): offsets added to each voice's own start value; the
    // offsets of every parameter that drives one property add up.
    VoiceGain,        // dB
    VoicePitch,       // semitones
    VoicePan,         // -1 .. +1 (the sum is clamped)
    VoiceOcclusion,   // 0 .. 1 (3D voices: Engine::setVoiceOcclusion; the sum is clamped)
    VoiceObstruction, // 0 .. 1 (3D voices)
    Extension,        // a module's target (registerParameterTarget): the music intensity, a bank's range
};
struct SceneParameterTarget {
    ParameterTargetKind kind = ParameterTargetKind::BusGain;
    std::string bus;
    std::string snapshot;      // SnapshotIntensity: the snapshot's id
    std::string send;          // SendGain: the send's target bus
    double initialValue = 0.0; // InsertParameter: the insert's own value (the scene's, else the default)
    double minValue = 0.0, maxValue = 0.0; // InsertParameter: the parameter's range
    int insert = 0;                        // InsertParameter
    std::string param;                     // InsertParameter: the parameter's name
    uint32_t parameterId = 0;              // InsertParameter: resolved at parse time
    std::string sound;    // VoiceGain/VoicePitch/VoicePan: the scene sound whose voices it drives
    std::string module;   // Extension: the key that names it ("music", "bank")
    std::string name;     // Extension: that key's value ("intensity", a bank id)
    std::string property; // Extension: its "property" ("" when it has none)
    mix::Curve curve;
    std::string pointer; // JSON pointer, for messages
};
// A global parameter has one value for the scene instance; a voice parameter one value per voice of the
// sounds its targets name (set with SceneTimeline::setVoiceParameter, segue_voice_set_parameter).
enum class ParameterScope : uint8_t { Global, Voice };
struct SceneParameter {
    std::string id;
    ParameterScope scope = ParameterScope::Global;
    double minValue = 0.0, maxValue = 1.0, defaultValue = 0.0;
    double seekPerSecond =
        0.0; // how fast the value moves towards a new target (units per second); 0: at once
    std::vector<SceneParameterTarget> targets;
    std::string pointer;
};

// A snapshot (mix state, docs/parameters.md#snapshots): a named set of bus gains and insert parameters
// that fades in when started and out when stopped. Its weight is its fade envelope (0..1) times its
// intensity (1, or what a parameter's SnapshotIntensity target gives). Active snapshots apply in order of
// priority (then file order), each on what the ones below left: an override moves a property towards its
// value by the weight, an offset adds its value times the weight.
enum class SnapshotMode : uint8_t {
    Override, // p += w * (value - p)
    Offset    // p += w * value
};
enum class SnapshotTargetKind : uint8_t {
    BusGain,         // dB, on the bus's gain_db and the parameters' offsets
    InsertParameter, // the parameter's plain value
    SendGain         // dB, on the send's gain_db and the parameters' offsets
};
struct SceneSnapshotTarget {
    SnapshotTargetKind kind = SnapshotTargetKind::BusGain;
    std::string bus;
    std::string send;                      // SendGain: the send's target bus
    int insert = 0;                        // InsertParameter
    std::string param;                     // InsertParameter: the parameter's name
    uint32_t parameterId = 0;              // InsertParameter: resolved at parse time
    double initialValue = 0.0;             // InsertParameter: the insert's own value
    double minValue = 0.0, maxValue = 0.0; // InsertParameter: the parameter's range
    double value = 0.0; // Override: the level it sets (dB or plain); Offset: what it adds at weight 1
    std::string pointer;
};
struct SceneSnapshot {
    std::string id;
    SnapshotMode mode = SnapshotMode::Override;
    int priority = 0;
    double fadeInSeconds = 0.0, fadeOutSeconds = 0.0; // from weight 0 to 1 and back; 0: at once
    bool active = false;                              // started at the scene's first frame
    std::vector<SceneSnapshotTarget> targets;
    std::string pointer;
};

// A ducking rule of the "ducking" section (docs/parameters.md#ducking-and-sidechain): `target` ducks by
// depthDb while `source` is active (its voices, or its level against thresholdDb). Times in frames at the
// scene's rate (from the *_ms keys, rounded to the nearest frame).
struct SceneDuckRule {
    std::string target, source;
    DuckTrigger trigger = DuckTrigger::Voices;
    double depthDb = -12.0, thresholdDb = -40.0;
    int64_t attackFrames = 0, holdFrames = 0, releaseFrames = 0;
    std::string pointer;
};

struct SceneDesc {
    std::string path; // the scene file
    int version = kSceneFormatVersion;
    int sampleRate = 48000;
    int outputChannels = 2; // "channels", or the layout's channel count
    std::optional<spatial::Layout>
        outputLayout; // "layout": for EngineConfig::outputLayout; empty: none given
    // "layout": "binaural": stereo output rendered binaurally (outputLayout is then Stereo). hrtfPath is
    // "hrtf" resolved against the scene's directory, or kDefaultHrtfPath; loadSceneHrtf loads it.
    bool binaural = false;
    std::string hrtfPath;
    double durationSeconds = 0.0; // 0 = until silence
    uint64_t seed = 0;
    InterpolationTier interpolation = InterpolationTier::Cubic;
    std::vector<SceneSound> sounds;
    std::vector<SceneBus> buses;    // in file order; parents may come later in the file. When the file has
                                    // "master", an entry with id "master" (parent "") is appended last.
    std::vector<SceneEvent> events; // sorted by frame, stable
    std::vector<SceneParameter> parameters;
    std::vector<SceneSnapshot> snapshots;
    std::vector<SceneDuckRule> ducking;
    std::vector<SceneListener> listeners; // by index; empty: the engine's default (listener 0 at the origin)
    std::vector<SceneAttenuation> attenuations;
    // Top-level sections claimed by modules (registerSceneSection), as JSON text; the module parses them.
    std::map<std::string, std::string> sections;
};

// ---- extension points for modules (plug-ins, music, banks) [control], before parsing scenes -------
// Lets a module claim a top-level key of scene files: the parser keeps its JSON text in
// SceneDesc::sections instead of rejecting the key as unknown.
void registerSceneSection(const std::string& key);
// A node type of a module: inserts of this type may carry any keys; the factory checks them and its
// messages start with `where` (the insert's JSON pointer).
using NodeFactory =
    std::function<Result<std::shared_ptr<Node>>(const SceneInsert& insert, const std::string& where)>;
void registerNodeType(const std::string& type, NodeFactory factory);
// What the parser needs to know of a parameter of a module's node type to check `set param` events.
struct NodeParameterRef {
    uint32_t id = 0;
    std::string unit;
    double minValue = 0.0, maxValue = 1.0;
    double initialValue = 0.0; // the value the insert starts with (its "params" entry, else the default)
    bool integer = false;      // stepped: values must be whole numbers
};
// Resolves parameter `name` of an insert of a module's type; errors start with `where` (the event's
// /param pointer) and name what was expected.
using NodeParameterResolver = std::function<Result<NodeParameterRef>(
    const SceneInsert& insert, const std::string& name, const std::string& where)>;
void registerNodeParameters(const std::string& type, NodeParameterResolver resolver);
const NodeParameterResolver* findNodeParameterResolver(const std::string& type);
// [control] Registered section keys and node types.
std::vector<std::string> registeredSceneSections();
std::vector<std::string> registeredNodeTypes();
const NodeFactory* findNodeFactory(const std::string& type);

class SceneRegistry;

// The HRTF data set a scene uses without "hrtf" (Debian's libmysofa-data: MIT KEMAR, normal pinna).
inline constexpr const char* kDefaultHrtfPath = "/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa";
// [control] For a binaural scene (SceneDesc::binaural): loads scene.hrtfPath prepared for `sampleRate`
// (EngineConfig::hrtf). The error names the scene file, /hrtf (or /layout for the default) and the SOFA
// file. A scene that is not binaural gives nullptr.
Result<std::shared_ptr<const spatial::Hrtf>> loadSceneHrtf(const SceneDesc& scene, int sampleRate);

// [control] Reads and validates a scene file. `sampleRate` > 0 overrides the scene's rate (times in
// seconds are converted with the rate actually used). Sections and node types are those of `registry`
// (SceneRegistry::global() when not given).
Result<SceneDesc> loadSceneFile(const std::string& path, int sampleRateOverride = 0);
Result<SceneDesc> loadSceneFile(const std::string& path, int sampleRateOverride,
                                const SceneRegistry& registry);
// [control] Same, from text; `path` names the file in messages and is the base for relative paths.
Result<SceneDesc> parseScene(const std::string& jsonText, const std::string& path,
                             int sampleRateOverride = 0);
Result<SceneDesc> parseScene(const std::string& jsonText, const std::string& path, int sampleRateOverride,
                             const SceneRegistry& registry);

// A module's part of a running scene (the music engine, banks ...): created by applyScene after the
// core part when the scene has the module's section, and driven with the timeline.
class SceneExtension {
public:
    virtual ~SceneExtension() = default;
    // [control] Called before each block with the engine frame the block ends at; sends what is due
    // before it, with exact frames (like SceneTimeline::dispatch).
    virtual void dispatch(Engine& engine, int64_t untilFrame) = 0;
    // [control] True when the extension has nothing more to start (a render "until silence" may end).
    virtual bool finished() const = 0;
    // [control] Game parameter targets of the module (ParameterTargetKind::Extension): resolves `target`
    // to an index of the extension's own (-1: not one of this extension's), once, when the timeline is
    // made. The timeline then drives it with driveParameterTarget: from scene frame `frame` the target
    // moves linearly to `value`, reached at frame + rampFrames (0: at once). Calls come in frame order,
    // each before the dispatch() that covers its frame, so the extension can apply them frame-exact.
    virtual int resolveParameterTarget(const SceneParameterTarget& target) {
        (void)target;
        return -1;
    }
    virtual void driveParameterTarget(int target, double value, int64_t frame, int64_t rampFrames) {
        (void)target, (void)value, (void)frame, (void)rampFrames;
    }
};

// A module's check of a target of a game parameter that it registered (registerParameterTarget): the
// parser has read the target's key (`target.module`), its value (`target.name`), its "property" and its
// curve; the check runs once the module's sections have passed theirs, and refuses an unknown name or
// property, or curve values out of range, naming the file and `target.pointer`.
using ParameterTargetCheck =
    std::function<Result<void>(const SceneDesc& scene, const SceneParameterTarget& target)>;

// What applyScene built, by scene id.
struct SceneInstance {
    std::map<std::string, SoundHandle> sounds;
    std::map<std::string, BusHandle> buses;
    // The voices of this instance (its timeline, music and banks): Engine::stopGroup stops them and
    // cancels their starts still waiting, without touching another scene's voices.
    VoiceGroup group{};
    int64_t originFrame = 0;                                 // ApplyOptions::originFrame
    std::vector<std::shared_ptr<SceneExtension>> extensions; // in registration order
};

// [control] Creates a module's extension for a scene that has `section`. `instance` holds the core part
// (sounds and buses by id). Errors name the scene file and the JSON pointer inside the section.
using SceneExtensionFactory = std::function<Result<std::unique_ptr<SceneExtension>>(
    Engine& engine, const SceneDesc& scene, const SceneInstance& instance)>;
// Also registers `section` as with registerSceneSection.
void registerSceneExtension(const std::string& section, SceneExtensionFactory factory);

// A module's check of its section, so that loading stays all or nothing whoever loads the scene (a
// command that only reads the file, a game through the C API, a render): parseScene (and loadSceneFile)
// runs it, in registration order, on a scene that has the section once the core part is read, and returns
// its error instead of the scene. It sees the SceneDesc alone (sounds and buses by id, nothing loaded);
// what needs an engine (a sound's length) waits for the extension's factory in applyScene. Errors name the
// file and the JSON pointer, like the parser's.
using SceneSectionCheck = std::function<Result<void>(const SceneDesc& scene)>;

// What modules add to the scene format: section keys, node types and their parameters, and the extensions
// applyScene creates. A value the caller owns: a program (or a test) that wants its own set makes one,
// has the modules register into it (music::registerSceneExtensions(registry), ...) and passes it to
// parseScene / loadSceneFile / applyScene. The free functions above are the convenience for the
// process-wide SceneRegistry::global(), which the overloads without a registry use.
// Threads: [control]; a registry may be shared between threads (a mutex guards every call).
class SceneRegistry {
public:
    SceneRegistry();
    ~SceneRegistry();
    SceneRegistry(const SceneRegistry&) = delete;
    SceneRegistry& operator=(const SceneRegistry&) = delete;
    static SceneRegistry& global();

    void registerSection(const std::string& key);
    void registerNodeType(const std::string& type, NodeFactory factory);
    void registerNodeParameters(const std::string& type, NodeParameterResolver resolver);
    void registerExtension(const std::string& section, SceneExtensionFactory factory); // + the section
    void registerSectionCheck(const std::string& section, SceneSectionCheck check);    // + the section
    // A kind of game parameter target: a target object with key `key` (`{"music": "intensity", ...}`)
    // is read as a ParameterTargetKind::Extension target and checked by `check`.
    void registerParameterTarget(const std::string& key, ParameterTargetCheck check);

    std::vector<std::string> sections() const;
    std::vector<std::string> nodeTypes() const;
    // Stable pointers (valid while the registry lives; a type registered again replaces the value).
    const NodeFactory* findNodeFactory(const std::string& type) const;
    const NodeParameterResolver* findNodeParameterResolver(const std::string& type) const;
    std::vector<std::pair<std::string, SceneExtensionFactory>> extensions() const;      // registration order
    std::vector<std::pair<std::string, SceneSectionCheck>> sectionChecks() const;       // registration order
    std::vector<std::pair<std::string, ParameterTargetCheck>> parameterTargets() const; // by key, in order

private:
    struct State;
    std::unique_ptr<State> m_state;
};

struct ApplyOptions {
    // Prefixed to the engine names of the scene's buses, so that two instances (two scenes that both
    // have a bus "music", or one scene loaded again while its last instance fades out) never clash.
    // SceneInstance::buses stays keyed by the scene's own ids.
    std::string busNamePrefix;
    // The engine frame of the scene's time 0: its timeline, music and banks count from here (0 on a fresh
    // engine; a game loading a level later passes the frame it loads at).
    int64_t originFrame = 0;
    // The node types and extensions to use; null = SceneRegistry::global().
    const SceneRegistry* registry = nullptr;
};

// [control] Loads the sounds and builds the buses of `scene` in `engine`. The engine must run at
// scene.sampleRate (InvalidArgument otherwise: parse with that rate as the override). The returned
// buses map also holds "master". The instance gets a voice group of its own.
Result<SceneInstance> applyScene(Engine& engine, const SceneDesc& scene, const ApplyOptions& options = {});
// Same, with the node types and extensions of `registry`.
Result<SceneInstance> applyScene(Engine& engine, const SceneDesc& scene, const SceneRegistry& registry);

// Plays a scene's timeline into an engine: call before rendering each block, with the engine frame the
// block ends at; every event whose frame is before it is sent, carrying its frame.
// The timeline keeps pointers to `scene` and `instance`: both must outlive it.
class ParameterRunner;      // core/src/scene/ParameterRunner.h
class VoiceParameterRunner; // core/src/scene/VoiceParameterRunner.h

// A global game parameter of one scene, found once by name (SceneTimeline::findParameter), for a game that
// sets many of them every frame: a set by handle does no lookup by name.
struct GameParameterHandle {
    int32_t index = -1; // into the scene's parameters
    bool valid() const noexcept { return index >= 0; }
};

class SceneTimeline {
public:
    SceneTimeline(const SceneDesc& scene, const SceneInstance& instance);
    // [control] Sends the events with frame < untilFrame. Returns the number sent.
    // Also dispatches the instance's extensions.
    int dispatch(Engine& engine, int64_t untilFrame);
    // The scene's own events have all been sent and every extension has finished.
    bool finished() const;
    // [control] Sets game parameter `id` to `value` from scene frame `atFrame` (-1: the first frame not yet
    // dispatched; an earlier frame than that is moved to it). The value moves there at the parameter's
    // seek speed; its targets follow on a grid of kParameterGridFrames. NotFound for an unknown id (the
    // message lists the ids), InvalidArgument for a value outside the parameter's range.
    Result<void> setParameter(const std::string& id, double value, int64_t atFrame = -1);
    // [control] The handle of global game parameter `id` (NotFound as setParameter; InvalidArgument for a
    // voice parameter), and the same set by handle (NotFound for a handle this scene did not give).
    Result<GameParameterHandle> findParameter(const std::string& id) const;
    Result<void> setParameter(GameParameterHandle parameter, double value, int64_t atFrame = -1);
    // [control] The target value last set (the default before any set); NotFound for an unknown id.
    Result<double> parameter(const std::string& id) const;
    // [control] Starts (active) or stops snapshot `id` from scene frame `atFrame` (-1: the first frame not
    // yet dispatched), on the same grid as parameters: it fades in or out from its weight at that frame
    // at its fade rate. NotFound for an unknown id (the message lists the ids).
    Result<void> setSnapshot(const std::string& id, bool active, int64_t atFrame = -1);
    // [control] Whether snapshot `id` was last started (true) or stopped.
    Result<bool> snapshotActive(const std::string& id) const;
    // [control] Its weight (fade envelope times intensity, 0..1) at scene frame `frame` (-1: the first frame
    // not yet dispatched), as scheduled now.
    Result<double> snapshotWeight(const std::string& id, int64_t frame) const;
    // [control] The gain in dB that parameters and snapshots give bus `bus` at scene frame `frame` (-1: now),
    // as scheduled: what the mix is sent on the grid points. NotFound when none drives it.
    Result<double> drivenBusGainDb(const std::string& bus, int64_t frame) const;
    int64_t lastEventFrame() const; // -1 when the scene has no events

    // ---- voice parameters ("scope": "voice", docs/parameters.md#voice-parameters) [control] -------------
    // The scene's own plays get them by themselves; a voice the game starts of a scene sound (a handle
    // from the instance's sounds) gets them when the game asks: `play` made with voiceStartParams (the
    // voice starts where its parameters' defaults put it), then trackVoice with the handle, the play
    // parameters as the game wrote them and the voice's start in scene frames. Its bookkeeping is freed
    // once the engine says it has ended (Engine::voiceLive), at the next dispatch.
    bool hasVoiceParameters(const std::string& sound) const;
    PlayParams voiceStartParams(const std::string& sound, const PlayParams& play) const;
    void trackVoice(VoiceHandle voice, const std::string& sound, const PlayParams& play, int64_t startFrame);
    // Sets voice parameter `id` of `voice` from scene frame `atFrame` (-1: now), as setParameter does.
    // NotFound for a voice not tracked or an id its sound's parameters do not have (the message lists
    // them), InvalidArgument for a value out of range or a global parameter's id.
    Result<void> setVoiceParameter(VoiceHandle voice, const std::string& id, double value,
                                   int64_t atFrame = -1);
    Result<double> voiceParameter(VoiceHandle voice, const std::string& id) const;
    bool tracksVoice(VoiceHandle voice) const;
    size_t trackedVoices() const; // voices with voice parameters still tracked (their bookkeeping)

private:
    const std::vector<SceneEvent>* m_events;
    const std::vector<SceneListener>* m_listeners; // sent at the first dispatch
    bool m_listenersSent = false;
    const SceneInstance* m_instance;
    size_t m_next = 0;
    std::map<std::string, VoiceHandle> m_voices;
    struct ParamRamp {
        std::string bus;
        int insert = 0;
        uint32_t parameterId = 0;
        double from = 0.0, to = 0.0;
        int64_t startFrame = 0, frames = 1;
        ParamCurve curve = ParamCurve::Linear;
        int64_t nextFrame = 0; // the next point to send
    };
    std::vector<ParamRamp> m_ramps; // ramps in progress, in start order
    void sendRampPoints(Engine& engine, int64_t beforeFrame);
    std::shared_ptr<ParameterRunner> m_parameters; // null when the scene has no parameters or snapshots
    std::shared_ptr<VoiceParameterRunner> m_voiceParameters; // null when it has no voice parameters
};

// [control] Parses an insert chain written as a bus's "inserts" in a scene, `{"inserts": [{"type": ...},
// ...]}`, with the scene format's checks; errors read "<label>: /inserts/1/params/q: expected ...".
Result<std::vector<SceneInsert>> parseInsertChain(const std::string& jsonText, const std::string& label,
                                                  const SceneRegistry& registry);

// [control] Creates a built-in node by type name with parameters by name; the message names the
// insert's JSON pointer when the type or a parameter is unknown.
Result<std::shared_ptr<Node>> createBuiltinNode(const SceneInsert& insert, const std::string& where);
// Same, with the module node types of `registry`.
Result<std::shared_ptr<Node>> createBuiltinNode(const SceneInsert& insert, const std::string& where,
                                                const SceneRegistry& registry);

} // namespace segue
