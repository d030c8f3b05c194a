// MusicEngine: the coordinator. It owns the discrete-event simulation loop and the script, and hands
// each event to the room that owns it (map in MusicEngine.h).
//
// Threads: [control] only.
#include "segue/music/MusicEngine.h"

#include "engine/Stingers.h"
#include "engine/Succession.h"
#include "engine/Transitions.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

using namespace engine;

struct MusicEngine::Impl {
    explicit Impl(MusicSetup s)
        : setup(std::move(s)), log(setup.config.eventCapacity), intensity(setup, log.stats),
          midi(setup, intensity, log.stats), cues(setup, intensity, midi, log),
          succession(setup, intensity, cues, setup.config.seed), transitions(setup, cues, midi, log),
          stingers(setup, cues, log) {}

    // ---- immutable after create, then the rooms (each owns its state) -----------------------------
    const MusicSetup setup;
    MusicEventLog log;
    StemIntensity intensity;
    MidiPlayer midi;
    CueTimeline cues;
    Succession succession;
    Transitions transitions;
    Stingers stingers;

    // ---- the simulation and the script [control] --------------------------------------------------
    int64_t now = 0;
    std::vector<ScriptAction> timed; // sorted by frame (stable)
    std::vector<ScriptAction> byBar; // bar:beat actions, in order
    int64_t stopEndFrame = 0;

    void beat(int64_t at);
    void marker(int64_t at);
    void tick(int64_t at);
    void applyAction(const ScriptAction& a, int64_t at);
    void advance(int64_t until);
    void addAction(ScriptAction a);
};

void MusicEngine::Impl::beat(int64_t at) {
    CueInstance& current = cues.current();
    const Cue& cue = setup.cueAt(current.cue);
    const BarPosition pos = cue.meter.positionAtBeat(current.nextBeat);
    const bool downbeat = std::fabs(pos.beatInBar) < 1e-9;
    const bool counted = log.countBeat(at, downbeat, pos.beatInBar);
    if (setup.config.beatEvents && counted) {
        if (downbeat) log.emit(MusicEvent{MusicEventType::Bar, at, at, cue.id});
        log.emit(MusicEvent{MusicEventType::Beat, at, at, cue.id});
    }
    intensity.updateStems(current, StemChange::Beat, at, at);
    if (downbeat) intensity.updateStems(current, StemChange::Bar, at, at);
    // Script actions written as bar:beat fire on the first beat at or after their position.
    // They go first at this frame, in their order.
    size_t due = 0;
    const int64_t bar = log.musicBar();
    const int beatInBar = log.musicBeat();
    while (!byBar.empty() &&
           (byBar.front().bar < bar || (byBar.front().bar == bar && byBar.front().beat <= beatInBar))) {
        ScriptAction a = byBar.front();
        byBar.erase(byBar.begin());
        a.frame = at;
        timed.insert(timed.begin() + long(due++), a);
    }
    current.nextBeat += 1.0;
}

void MusicEngine::Impl::marker(int64_t at) {
    CueInstance& current = cues.current();
    const Cue& cue = setup.cueAt(current.cue);
    const CueMarker& m = cue.markers[current.nextMarker++];
    MusicEvent e{MusicEventType::Marker, at, at, cue.id};
    e.name = m.name;
    log.emit(e);
}

void MusicEngine::Impl::tick(int64_t at) {
    const int64_t next = intensity.tickAfter(at);
    if (cues.hasCurrent()) intensity.updateStems(cues.current(), StemChange::Immediate, at, next);
    for (CueInstance& u : cues.upcoming())
        intensity.updateStems(u, StemChange::Immediate, at, next);
    intensity.ticked(at);
}

void MusicEngine::Impl::applyAction(const ScriptAction& a, int64_t at) {
    switch (a.type) {
    case ActionType::SetCategory: {
        if (!succession.setCategory(a.name, cues.playing())) return;
        MusicEvent e{MusicEventType::CategoryChanged, at, at};
        e.name = a.name;
        log.emit(e);
        const int cue = succession.pickNext(at);
        if (cue >= 0) transitions.transition(at, cue);
        break;
    }
    case ActionType::SetIntensity:
        intensity.set(a.value, a.rampFrames, at);
        break;
    case ActionType::Stinger:
        stingers.play(setup.score->findStinger(a.name), at);
        break;
    case ActionType::OverridePick:
        succession.overridePick(setup.score->findCue(a.name));
        break;
    case ActionType::Stop:
        stopEndFrame = std::max(stopEndFrame, transitions.stop(a.fade, a.sync, at));
        succession.clearCategory();
        break;
    }
}

void MusicEngine::Impl::advance(int64_t until) {
    for (int64_t guard = 0; guard < (int64_t(1) << 40); ++guard) {
        const CueInstance& current = cues.current();
        const int64_t fAction = timed.empty() ? kNever : timed.front().frame;
        const int64_t fBecome = cues.upcoming().empty() ? kNever : cues.upcoming().front().syncFrame;
        const int64_t fCommit = succession.commitFrame();
        const int64_t fBeat = cues.hasCurrent() ? current.clock.frameOfBeat(current.nextBeat) : kNever;
        int64_t fMarker = kNever;
        if (cues.hasCurrent() && current.nextMarker < setup.cueAt(current.cue).markers.size())
            fMarker = current.clock.frameOfBeat(setup.cueAt(current.cue).markers[current.nextMarker].beat);
        const int64_t fTick = intensity.nextTick();
        const int64_t fStinger = stingers.nextFrame();
        const int64_t fMidi = midi.nextFrame();
        // MIDI comes last at a frame, so a transition or stop at that frame is known before notes start.
        const int64_t f = std::min({fAction, fBecome, fCommit, fBeat, fMarker, fTick, fStinger, fMidi});
        if (f >= until) break;
        if (f == fAction) {
            const ScriptAction a = timed.front();
            timed.erase(timed.begin());
            applyAction(a, f);
        } else if (f == fBecome) {
            cues.becomeCurrent(f);
        } else if (f == fCommit) {
            succession.commit(f);
        } else if (f == fBeat) {
            beat(f);
        } else if (f == fMarker) {
            marker(f);
        } else if (f == fTick) {
            tick(f);
        } else if (f == fStinger) {
            stingers.played(f);
        } else {
            midi.step(f);
        }
    }
    now = std::max(now, until);
    cues.forgetEnded(now);
    if (!cues.playing()) byBar.clear();
}

void MusicEngine::Impl::addAction(ScriptAction a) {
    if (a.frame < 0 && a.bar > 0) {
        // By position, then in the order given: an earlier bar never waits behind a later one.
        const auto it =
            std::upper_bound(byBar.begin(), byBar.end(), a, [](const ScriptAction& x, const ScriptAction& y) {
                return x.bar != y.bar ? x.bar < y.bar : x.beat < y.beat;
            });
        byBar.insert(it, std::move(a));
        return;
    }
    a.frame = std::max(a.frame < 0 ? now : a.frame, now);
    const auto it = std::upper_bound(timed.begin(), timed.end(), a.frame,
                                     [](int64_t f, const ScriptAction& x) { return f < x.frame; });
    timed.insert(it, std::move(a));
}

namespace {
// A game action at `atFrame` (-1 = now).
ScriptAction action(ActionType type, int64_t atFrame, std::string name = {}) {
    ScriptAction a;
    a.type = type;
    a.name = std::move(name);
    a.frame = atFrame;
    return a;
}
} // namespace

Result<std::unique_ptr<MusicEngine>> MusicEngine::create(std::shared_ptr<const Score> score,
                                                         const MusicEngineConfig& config,
                                                         std::map<std::string, MusicSound> sounds,
                                                         std::map<std::string, BusHandle> buses,
                                                         MusicOutput& output) {
    if (!score) return makeError(ErrorCode::InvalidArgument, "music engine: no score");
    if (config.sampleRate < 8000 || config.sampleRate > 192000)
        return makeError(ErrorCode::InvalidArgument, "music engine: sample rate out of 8000..192000");
    Result<MusicSetup> setup = MusicSetup::build(score, config, sounds, buses, output);
    if (!setup) return std::move(setup).error();
    auto engine =
        std::unique_ptr<MusicEngine>(new MusicEngine(std::make_unique<Impl>(std::move(setup).value())));
    engine->setScript(score->script);
    if (!score->initialCategory.empty())
        engine->m_impl->timed.insert(engine->m_impl->timed.begin(),
                                     action(ActionType::SetCategory, 0, score->initialCategory));
    return engine;
}

MusicEngine::MusicEngine(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
MusicEngine::~MusicEngine() = default;

void MusicEngine::setCategory(const std::string& category, int64_t atFrame) {
    m_impl->addAction(action(ActionType::SetCategory, atFrame, category));
}

void MusicEngine::setIntensity(double intensity, int64_t atFrame, int64_t rampFrames) {
    ScriptAction a = action(ActionType::SetIntensity, atFrame);
    a.value = intensity;
    a.rampFrames = rampFrames;
    m_impl->addAction(a);
}

void MusicEngine::triggerStinger(const std::string& stinger, int64_t atFrame) {
    m_impl->addAction(action(ActionType::Stinger, atFrame, stinger));
}

void MusicEngine::stop(const MusicFade& fade, ExitSync sync, int64_t atFrame) {
    ScriptAction a = action(ActionType::Stop, atFrame);
    a.fade = fade;
    a.sync = sync;
    m_impl->addAction(a);
}

void MusicEngine::overrideNextPick(const std::string& cue, int64_t atFrame) {
    m_impl->addAction(action(ActionType::OverridePick, atFrame, cue));
}

void MusicEngine::setScript(std::vector<ScriptAction> script) {
    // Script actions that have not happened yet are replaced; API actions stay.
    auto& timed = m_impl->timed;
    timed.erase(
        std::remove_if(timed.begin(), timed.end(), [](const ScriptAction& a) { return !a.pointer.empty(); }),
        timed.end());
    m_impl->byBar.clear();
    for (ScriptAction& a : script)
        m_impl->addAction(std::move(a));
}

void MusicEngine::advance(int64_t untilFrame) {
    m_impl->advance(untilFrame);
}

std::vector<MusicEvent> MusicEngine::takeEvents() {
    return m_impl->log.take();
}

bool MusicEngine::finished() const {
    const Impl& m = *m_impl;
    return !m.cues.playing() && m.timed.empty() && m.byBar.empty() && m.midi.empty() &&
           m.now >= m.stopEndFrame;
}

int64_t MusicEngine::now() const {
    return m_impl->now;
}

int64_t MusicEngine::nextBeatFrame(int64_t frame) const {
    return m_impl->cues.hasCurrent() ? m_impl->cues.current().clock.nextBeatFrame(frame) : frame;
}
int64_t MusicEngine::nextBarFrame(int64_t frame) const {
    return m_impl->cues.hasCurrent() ? m_impl->cues.current().clock.nextBarFrame(frame, 1) : frame;
}
int64_t MusicEngine::nextGridFrame(int64_t frame) const {
    if (!m_impl->cues.hasCurrent()) return frame;
    const CueInstance& current = m_impl->cues.current();
    return current.clock.nextGridFrame(frame, m_impl->setup.cueAt(current.cue).gridBeats, 0.0);
}
std::string MusicEngine::currentKey() const {
    return m_impl->cues.hasCurrent() ? m_impl->setup.cueAt(m_impl->cues.current().cue).key : std::string();
}
std::string MusicEngine::currentCue() const {
    return m_impl->cues.hasCurrent() ? m_impl->setup.cueAt(m_impl->cues.current().cue).id : std::string();
}
std::string MusicEngine::currentCategory() const {
    return m_impl->succession.category();
}
double MusicEngine::intensityAt(int64_t frame) const {
    return m_impl->intensity.intensityAt(frame);
}
const MusicClock* MusicEngine::currentClock() const {
    return m_impl->cues.hasCurrent() ? &m_impl->cues.current().clock : nullptr;
}
const Score& MusicEngine::score() const {
    return *m_impl->setup.score;
}
MusicStats MusicEngine::stats() const {
    return m_impl->log.stats;
}
int64_t MusicEngine::musicBars() const {
    return m_impl->log.musicBar();
}
void MusicEngine::recordPicks(bool enabled) {
    m_impl->succession.recordPicks(enabled);
}
const std::vector<PickRecord>& MusicEngine::picks() const {
    return m_impl->succession.picks();
}

} // namespace segue::music
