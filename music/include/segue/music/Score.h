#pragma once
// Score: the immutable description of an interactive score (a scene's "music" section, docs/music.md):
// cues, containers, categories, transition rules, stingers and a script of game actions.
//
// Aims:
//   - Shared and immutable after parsing (Cue / CuePlayback split: what plays lives in MusicEngine).
//   - Cue time: beat 0 is the entry marker; the audio file starts at beat -pickupBeats; the exit marker
//     is at exitBeats; what follows it in the file is the tail, which overlaps the next cue.
//   - A cue holds one or more stems that play in lockstep: audio (a scene sound) or MIDI (a clip whose
//     events the engine sends to an instrument node of the graph at their exact frames). CueKind::Midi
//     marks a cue written with "midi" (one MIDI stem); stems of any cue may be either kind.
//
// Threads: [any] once built (read-only).

#include "segue/core/Error.h"
#include "segue/core/Types.h"
#include "segue/music/MusicClock.h"
#include "segue/music/Selector.h"
#include "segue/music/midi/MidiClip.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace segue::music {

enum class LengthUnit : uint8_t { Beats, Bars, Seconds };

// A length or an offset in musical or clock time, converted to frames at the point it applies.
struct MusicLength {
    double value = 0.0;
    LengthUnit unit = LengthUnit::Beats;
};

struct MusicFade {
    MusicLength length{}; // 0 = no fade
    MusicLength offset{}; // from the sync point to the start of the fade; negative = before it
    FadeCurve curve = FadeCurve::Linear;
};

// When a stem's gain may follow a change of intensity.
enum class StemChange : uint8_t { Immediate, Beat, Bar };

struct CurvePoint {
    double intensity = 0.0;
    double gainDb = 0.0; // <= -144 is silence
};

// Where a MIDI stem's events go: insert `insert` of bus `bus` (an instrument node, e.g. a "plugin" insert).
struct MidiTarget {
    std::string bus;
    int insert = 0;
};

struct Stem {
    std::string id;
    std::string sound; // id in the scene's "sounds" (audio stems)
    std::string bus;   // scene bus id; empty = the score's bus
    // MIDI stems: a clip (from a Standard MIDI File or written in the scene) played through `instrument`.
    // Gains (curve + gain_db + the cue's) scale note-on velocities; see docs/scene-format.md.
    std::shared_ptr<const midi::MidiClip> midi;
    MidiTarget instrument;
    double gainDb = 0.0;           // added to the curve
    std::vector<CurvePoint> curve; // empty = always 0 dB
    StemChange changeAt = StemChange::Immediate;
    MusicLength ramp{0.05, LengthUnit::Seconds}; // how long a change takes once allowed
};

struct CueMarker {
    std::string name;
    double beat = 0.0; // from the entry marker
};

enum class CueKind : uint8_t { Audio, Midi };

struct Cue {
    std::string id;
    CueKind kind = CueKind::Audio;
    std::vector<Stem> stems;
    TempoMap tempo;
    MeterMap meter;
    std::string key;
    double gridBeats = 1.0;
    double pickupBeats = 0.0;       // audio before the entry marker
    double exitBeats = 16.0;        // entry marker to exit marker (length_bars converted with the meter)
    double tailBeats = -1.0;        // audio after the exit marker that plays on; -1 = the rest of the file
    std::vector<CueMarker> markers; // sorted by beat
    std::vector<std::string> categories;
    double intensityMin = 0.0;
    double intensityMax = 1.0;
    int loops = 1; // times it repeats when picked; 0 = until something else is asked for
    double gainDb = 0.0;
};

struct ContainerChild {
    bool isContainer = false;
    int index = -1; // into Score::cues or Score::containers
    double weight = 1.0;
};

struct Container {
    std::string id;
    SelectorConfig selector{}; // resetTimeoutFrames filled at the score's rate
    RepetitionScope scope = RepetitionScope::Container;
    int loopCount = 1; // Sequence: passes over the children; else picks; 0 = forever
    std::vector<ContainerChild> children;
};

// Which cues a transition rule matches.
struct RuleMatch {
    enum class Kind : uint8_t { Any, Category, Cue } kind = Kind::Any;
    std::string name;
};

enum class ExitSync : uint8_t {
    Immediate,
    NextGrid,
    NextBeat,
    NextBar,
    NextBars,
    NextMarker,
    NamedMarker,
    ExitMarker,
    CueEnd
};
enum class EntryMode : uint8_t { EntryMarker, SameBeat, NamedMarker, LastExit };

struct TransitionRule {
    RuleMatch from, to;
    ExitSync exit = ExitSync::NextBar;
    int everyBars = 1;      // NextBars
    std::string exitMarker; // NamedMarker
    EntryMode entry = EntryMode::EntryMarker;
    std::string entryMarker; // EntryMode::NamedMarker
    int bridge = -1;         // a cue index, or -1
    MusicFade fadeOut{}, fadeIn{};
    std::string pointer; // where the rule is in the file (for reports)
};

enum class StingerSync : uint8_t { Immediate, NextGrid, NextBeat, NextBar, NextMarker };

struct Stinger {
    std::string id;
    int cue = -1;
    StingerSync sync = StingerSync::NextBeat;
    double cooldownSeconds = 0.0;
    double gainDb = 0.0;
    std::string bus; // empty = the score's stinger bus
};

// Game actions (scripts and the API).
enum class ActionType : uint8_t { SetCategory, SetIntensity, Stinger, Stop, OverridePick };

struct ScriptAction {
    ActionType type = ActionType::SetCategory;
    int64_t frame = -1; // from "time_s"; -1 when given as bar:beat
    int64_t bar = 0;    // 1-based music bar (counted since the music started) for "at"
    int beat = 1;       // 1-based beat in that bar
    std::string name;   // category, stinger or cue id
    double value = 0.0; // intensity
    int64_t rampFrames = 0;
    MusicFade fade{};                    // Stop
    ExitSync sync = ExitSync::Immediate; // Stop
    std::string pointer;
};

struct Score {
    int sampleRate = 48000;
    std::string bus;        // default bus of cues ("" = master)
    std::string stingerBus; // default bus of stingers
    std::vector<Cue> cues;
    std::vector<Container> containers;
    std::vector<std::pair<std::string, int>> categories; // category -> root container index
    std::vector<TransitionRule> transitions;
    std::vector<Stinger> stingers;
    std::string initialCategory;
    double initialIntensity = 0.0;
    std::vector<ScriptAction> script; // sorted: time-based by frame, then bar:beat ones in file order
    double scriptDurationSeconds = 0.0;

    int findCue(const std::string& id) const;
    int findStinger(const std::string& id) const;
    int findCategory(const std::string& name) const; // root container index, or -1
};

} // namespace segue::music
