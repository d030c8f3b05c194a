// MusicEngine: the discrete-event simulation that sequences cues and issues frame-stamped Engine commands.
//
// Threads: [control] only.
#include "segue/music/MusicEngine.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>

namespace segue::music {

namespace {
constexpr int64_t kNever = std::numeric_limits<int64_t>::max();
constexpr uint32_t kContainerKeyBit = 0x80000000u;
} // namespace

const char* toString(MusicEventType type) noexcept {
    switch (type) {
    case MusicEventType::Beat:
        return "beat";
    case MusicEventType::Bar:
        return "bar";
    case MusicEventType::CueStart:
        return "cue_start";
    case MusicEventType::CueEnd:
        return "cue_end";
    case MusicEventType::Marker:
        return "marker";
    case MusicEventType::TransitionScheduled:
        return "transition_scheduled";
    case MusicEventType::TransitionPerformed:
        return "transition_performed";
    case MusicEventType::StingerScheduled:
        return "stinger_scheduled";
    case MusicEventType::StingerPlayed:
        return "stinger_played";
    case MusicEventType::StingerRejected:
        return "stinger_rejected";
    case MusicEventType::CategoryChanged:
        return "category_changed";
    case MusicEventType::Stopped:
        return "stopped";
    }
    return "?";
}

VoiceHandle RecordingMusicOutput::play(SoundHandle sound, const PlayParams& p) {
    ++count;
    const VoiceHandle voice{m_next++};
    if (m_keep)
        commands.push_back(
            {Kind::Play, voice, sound, p.startFrame, p.offsetFrames, p.gainDb, p.fadeIn.curve});
    return voice;
}

void RecordingMusicOutput::stop(VoiceHandle voice, const Fade& fade, int64_t atFrame) {
    ++count;
    if (m_keep) commands.push_back({Kind::Stop, voice, {}, atFrame, fade.frames, 0.0, fade.curve});
}

void RecordingMusicOutput::setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame,
                                        int64_t rampFrames) {
    ++count;
    if (m_keep) commands.push_back({Kind::Gain, voice, {}, atFrame, rampFrames, gainDb, FadeCurve::Linear});
}

void RecordingMusicOutput::sendMidi(BusHandle bus, int insert, const uint8_t (&message)[3], int64_t atFrame) {
    ++count;
    if (m_keep) midi.push_back({atFrame, bus, insert, {message[0], message[1], message[2]}});
}

struct MusicEngine::Impl {
    struct StemVoice {
        VoiceHandle voice;
        int stem;
        double targetDb;
        int64_t startFrame; // gain changes before it are sent at it (the voice does not exist before)
    };
    struct Instance {
        int cue = -1; // -1: silence (after a stop or when nothing is left to play)
        MusicClock clock;
        double startBeat = 0.0;
        int64_t syncFrame = 0;       // becomes current here
        int64_t firstVoiceFrame = 0; // its first voice starts here (pickups start before syncFrame)
        int64_t exitFrame = 0;
        int64_t endFrame = 0;  // its audio ends
        int64_t cutFrame = -1; // a transition leaves it here (fades already issued)
        int repeatsLeft = 1;   // -1 = forever
        std::vector<StemVoice> stems;
        std::string transitionFrom;
        double nextBeat = 0.0; // the next whole beat to report
        size_t nextMarker = 0;
        std::vector<uint32_t> midi; // its MIDI stems' playbacks (ids in midiPlays)
    };
    // One pass of a MIDI stem's clip (see "MIDI stems" in MusicEngine.h).
    struct MidiPlayback {
        uint32_t id = 0;
        int cue = -1;
        int stem = -1;
        const midi::MidiClip* clip = nullptr; // owned by the score
        MusicClock clock;
        BusHandle bus{};
        int insert = 0;
        bool isStinger = false;
        double extraGainDb = 0.0;
        size_t cursor = 0;                    // the next clip event
        int64_t startFrame = 0;               // events before it are skipped
        int64_t stopFrame = 0;                // no note-on at or after it; held notes are released here
        int64_t nextFrame = 0;                // the next event's frame or stopFrame, whichever is first
        std::array<uint8_t, 16 * 128> held{}; // notes on, per channel and key
        uint16_t sustained = 0;               // channels with the sustain pedal down
        uint16_t bent = 0;                    // channels with the pitch bend off centre
    };
    struct PlaylistFrame {
        int container;
        int remaining; // -1 = forever
    };
    struct LiveVoice {
        VoiceHandle voice;
        int64_t startFrame;
        int64_t endFrame;
    };
    struct PendingStinger {
        int64_t frame;
        int stinger;
    };

    // ---- immutable after create -------------------------------------------------------------------
    std::shared_ptr<const Score> score;
    MusicEngineConfig config;
    MusicOutput* out = nullptr;
    std::vector<std::vector<MusicSound>> stemSounds; // per cue, per stem
    std::vector<std::vector<BusHandle>> stemBuses;
    std::vector<std::vector<int>> stemInserts; // MIDI stems: the instrument's insert index
    std::vector<BusHandle> stingerBuses;
    std::vector<int64_t> pickupFrames; // per cue, at the engine rate
    int64_t maxPickupFrames = 0;
    int64_t lookaheadFrames = 0;
    int64_t tickFrames = 480;

    // ---- simulation state [control] ---------------------------------------------------------------
    SeededRandom random;
    RepetitionHistory globalHistory;
    std::vector<Selector> selectors;
    int64_t now = 0;
    int64_t simFrame = 0;
    bool hasCurrent = false;
    Instance current;
    std::deque<Instance> upcoming;
    std::vector<LiveVoice> live;
    std::string category;
    int categoryRoot = -1;
    std::vector<PlaylistFrame> stack;
    int forcedCue = -1;
    double intensityFrom = 0.0, intensityTo = 0.0;
    int64_t intensityStart = 0, intensityLength = 0;
    int64_t nextTick = kNever, ticksUntil = -1;
    std::vector<ScriptAction> timed;  // sorted by frame (stable)
    std::vector<ScriptAction> byBar;  // bar:beat actions, in order
    std::vector<double> lastExitBeat; // per cue, -1 = none
    std::vector<int64_t> stingerLastSync;
    std::vector<PendingStinger> stingerEmits;
    int64_t musicBar = 0;
    int musicBeat = 0;
    int64_t lastBeatFrame = -1; // frame of the last beat counted
    int64_t stopEndFrame = 0;
    std::vector<MusicEvent> events;
    MusicStats stats;
    bool recordingPicks = false;
    std::vector<PickRecord> picks;
    std::vector<MidiPlayback> midiPlays; // in creation order (the order messages at one frame are sent)
    uint32_t nextMidiId = 1;

    int rate() const { return config.sampleRate; }
    const Cue& cueAt(int index) const { return score->cues[size_t(index)]; }

    void emit(MusicEvent e) {
        if (events.size() >= config.eventCapacity) {
            ++stats.eventsDropped;
            return;
        }
        e.bar = musicBar;
        e.beat = musicBeat;
        events.push_back(std::move(e));
    }

    // ---- intensity and stems ------------------------------------------------------------------------
    double intensityAt(int64_t frame) const {
        if (intensityLength <= 0 || frame >= intensityStart + intensityLength)
            return frame < intensityStart ? intensityFrom : intensityTo;
        if (frame <= intensityStart) return intensityFrom;
        return intensityFrom +
               (intensityTo - intensityFrom) * double(frame - intensityStart) / double(intensityLength);
    }

    static double curveDb(const Stem& stem, double intensity) {
        if (stem.curve.empty()) return stem.gainDb;
        double db = stem.curve.front().gainDb;
        if (intensity >= stem.curve.back().intensity) {
            db = stem.curve.back().gainDb;
        } else {
            for (size_t i = 1; i < stem.curve.size(); ++i) {
                const CurvePoint& a = stem.curve[i - 1];
                const CurvePoint& b = stem.curve[i];
                if (intensity < a.intensity) break;
                if (intensity <= b.intensity) {
                    db = a.gainDb +
                         (b.gainDb - a.gainDb) * (intensity - a.intensity) / (b.intensity - a.intensity);
                    break;
                }
            }
        }
        if (db <= -143.9) return -300.0; // silence
        return db + stem.gainDb;
    }

    // Non-negative length in frames, measured from `at` (beats and bars follow the clock's tempo there).
    int64_t lengthFrames(const MusicClock& clock, int64_t at, const MusicLength& length) const {
        const double value = std::max(0.0, length.value);
        switch (length.unit) {
        case LengthUnit::Seconds:
            return int64_t(std::llround(value * rate()));
        case LengthUnit::Beats:
            return clock.framesForBeats(at, value);
        case LengthUnit::Bars:
            return clock.framesForBeats(at,
                                        value * clock.meter().positionAtBeat(clock.beatAt(at)).beatsPerBar);
        }
        return 0;
    }
    // Signed offset in frames from `at` (negative lengths count backwards).
    int64_t offsetFrames(const MusicClock& clock, int64_t at, const MusicLength& length) const {
        if (length.unit == LengthUnit::Seconds) return int64_t(std::llround(length.value * rate()));
        double beats = length.value;
        if (length.unit == LengthUnit::Bars)
            beats *= clock.meter().positionAtBeat(clock.beatAt(at)).beatsPerBar;
        return clock.frameOfBeat(clock.beatAt(at) + beats) - at;
    }

    void setStemGain(StemVoice& sv, double targetDb, int64_t at, int64_t ramp) {
        if (std::fabs(targetDb - sv.targetDb) < 1e-9) return;
        sv.targetDb = targetDb;
        out->setVoiceGain(sv.voice, targetDb, std::max(at, sv.startFrame), ramp);
        ++stats.commands;
    }

    void updateStems(Instance& inst, StemChange kind, int64_t at, int64_t nextAt) {
        if (inst.cue < 0) return;
        const Cue& cue = cueAt(inst.cue);
        for (StemVoice& sv : inst.stems) {
            const Stem& stem = cue.stems[size_t(sv.stem)];
            if (stem.changeAt != kind || stem.curve.empty()) continue;
            const int64_t stemRamp = std::max<int64_t>(1, lengthFrames(inst.clock, at, stem.ramp));
            const double target =
                curveDb(stem, intensityAt(kind == StemChange::Immediate ? nextAt : at)) + cue.gainDb;
            const int64_t ramp = kind == StemChange::Immediate ? std::max(stemRamp, nextAt - at) : stemRamp;
            setStemGain(sv, target, at, ramp);
        }
    }

    // ---- cue instances ------------------------------------------------------------------------------
    // Schedules cue `cueIndex` so that its beat `startBeat` sounds at `syncFrame`. With `pickup` (and
    // startBeat 0) the audio before the entry marker plays before syncFrame. No voice starts before
    // `earliest`; what would have is skipped. `fadeStart`/`fade` shape the start (fade.frames 0 = none).
    Instance makeInstance(int cueIndex, int64_t syncFrame, double startBeat, bool pickup, int64_t earliest,
                          int64_t fadeStart, Fade fade, BusHandle busOverride = {}, double extraGainDb = 0.0,
                          bool isStinger = false) {
        Instance inst;
        inst.cue = cueIndex;
        inst.syncFrame = syncFrame;
        inst.startBeat = startBeat;
        const Cue& cue = cueAt(cueIndex);
        inst.clock = MusicClock(cue.tempo, cue.meter, rate(), syncFrame, startBeat);
        inst.exitFrame = inst.clock.frameOfBeat(cue.exitBeats);
        inst.repeatsLeft = cue.loops == 0 ? -1 : cue.loops;
        inst.nextBeat = std::ceil(startBeat - 1e-9);
        while (inst.nextMarker < cue.markers.size() && cue.markers[inst.nextMarker].beat < startBeat - 1e-9)
            ++inst.nextMarker;
        int64_t voiceStart =
            (pickup && startBeat == 0.0) ? inst.clock.frameOfBeat(-cue.pickupBeats) : syncFrame;
        if (fade.frames > 0 && fadeStart > voiceStart)
            voiceStart = fadeStart; // a fade-in skips what is before it
        voiceStart = std::max(voiceStart, earliest);
        inst.firstVoiceFrame = kNever;
        inst.endFrame = syncFrame;
        const double intensity = intensityAt(syncFrame);
        for (size_t s = 0; s < cue.stems.size(); ++s) {
            const Stem& stem = cue.stems[s];
            if (stem.midi) {
                MidiPlayback pb;
                pb.id = nextMidiId++;
                pb.cue = cueIndex;
                pb.stem = int(s);
                pb.clip = stem.midi.get();
                pb.clock = inst.clock;
                pb.bus = stemBuses[size_t(cueIndex)][s];
                pb.insert = stemInserts[size_t(cueIndex)][s];
                pb.isStinger = isStinger;
                pb.extraGainDb = extraGainDb;
                pb.startFrame = voiceStart;
                double endBeat = pb.clip->endBeat;
                if (!isStinger && cue.tailBeats >= 0.0)
                    endBeat = std::min(endBeat, cue.exitBeats + cue.tailBeats);
                pb.stopFrame = std::max(voiceStart, inst.clock.frameOfBeat(endBeat));
                scheduleMidi(pb);
                inst.midi.push_back(pb.id);
                inst.firstVoiceFrame = std::min(inst.firstVoiceFrame, voiceStart);
                inst.endFrame = std::max(inst.endFrame, pb.stopFrame);
                midiPlays.push_back(pb);
                continue;
            }
            const MusicSound& sound = stemSounds[size_t(cueIndex)][s];
            const double ratio = double(sound.sampleRate) / double(rate());
            const MusicClock source(cue.tempo, cue.meter, sound.sampleRate, 0, -cue.pickupBeats);
            const int64_t sourceAtSync = source.frameOfBeat(startBeat);
            int64_t start = voiceStart;
            int64_t offset = sourceAtSync + int64_t(std::llround(double(start - syncFrame) * ratio));
            if (offset < 0) { // the file starts later than asked (a pickup longer than the file's)
                start += int64_t(std::ceil(double(-offset) / ratio));
                offset = 0;
            }
            if (offset >= sound.frames) continue;
            Fade fadeIn{};
            if (fade.frames > 0)
                fadeIn = Fade{std::max<int64_t>(0, fade.frames - std::max<int64_t>(0, start - fadeStart)),
                              fade.curve};
            PlayParams params;
            params.bus = busOverride.valid() ? busOverride : stemBuses[size_t(cueIndex)][s];
            const double gainDb =
                isStinger ? stem.gainDb + cue.gainDb + extraGainDb : curveDb(stem, intensity) + cue.gainDb;
            params.gainDb = gainDb;
            params.offsetFrames = offset;
            params.startFrame = start;
            params.fadeIn = fadeIn;
            const VoiceHandle voice = out->play(sound.handle, params);
            ++stats.commands;
            int64_t end = start + int64_t(std::ceil(double(sound.frames - offset) / ratio - 1e-9));
            if (!isStinger && cue.tailBeats >= 0.0) {
                const int64_t stopAt = std::max(start, inst.clock.frameOfBeat(cue.exitBeats + cue.tailBeats));
                if (stopAt < end) {
                    out->stop(voice, {}, stopAt);
                    ++stats.commands;
                    end = stopAt;
                }
            }
            live.push_back({voice, start, end});
            inst.stems.push_back({voice, int(s), gainDb, start});
            inst.firstVoiceFrame = std::min(inst.firstVoiceFrame, start);
            inst.endFrame = std::max(inst.endFrame, end);
        }
        if (inst.firstVoiceFrame == kNever) inst.firstVoiceFrame = syncFrame;
        return inst;
    }

    // ---- MIDI stems --------------------------------------------------------------------------------
    int64_t eventFrame(const MidiPlayback& pb, size_t i) const {
        return pb.clock.frameOfBeat(pb.clip->events[i].beat);
    }

    // Skips what lies before the start and finds the next frame the playback has something to do.
    void scheduleMidi(MidiPlayback& pb) const {
        while (pb.cursor < pb.clip->events.size() && eventFrame(pb, pb.cursor) < pb.startFrame)
            ++pb.cursor;
        const int64_t next = pb.cursor < pb.clip->events.size() ? eventFrame(pb, pb.cursor) : kNever;
        pb.nextFrame = std::min(next, pb.stopFrame);
    }

    // Ends a playback at `frame` (never later than it would end anyway).
    void stopMidi(uint32_t id, int64_t frame) {
        for (MidiPlayback& pb : midiPlays)
            if (pb.id == id && frame < pb.stopFrame) {
                pb.stopFrame = std::max(frame, simFrame);
                scheduleMidi(pb);
            }
    }

    // The gain (dB) a MIDI stem's note-on at `frame` plays with: the curve read at the last point the
    // stem allows a change (the note's frame, its beat or its bar line), plus the stem's and cue's gains.
    double midiGainDb(const MidiPlayback& pb, int64_t frame) const {
        const Cue& cue = cueAt(pb.cue);
        const Stem& stem = cue.stems[size_t(pb.stem)];
        if (pb.isStinger) return stem.gainDb + cue.gainDb + pb.extraGainDb;
        int64_t at = frame;
        if (stem.changeAt != StemChange::Immediate) {
            const double beat = pb.clock.beatAt(frame);
            double from = std::floor(beat + 1e-9);
            if (stem.changeAt == StemChange::Bar)
                from = beat - pb.clock.meter().positionAtBeat(beat).beatInBar;
            at = std::min(frame, pb.clock.frameOfBeat(from));
        }
        return curveDb(stem, intensityAt(at)) + cue.gainDb;
    }

    void sendMidi(const MidiPlayback& pb, uint8_t status, uint8_t data1, uint8_t data2, int64_t frame) {
        const uint8_t message[3] = {status, data1, data2};
        out->sendMidi(pb.bus, pb.insert, message, frame);
        ++stats.midiMessages;
        ++stats.commands;
    }

    void midiEvent(MidiPlayback& pb, const midi::MidiClipEvent& e, int64_t frame) {
        const uint8_t status = e.bytes[0], type = status & 0xF0, channel = status & 0x0F;
        uint8_t& held = pb.held[size_t(channel) * 128 + (e.bytes[1] & 0x7F)];
        switch (type) {
        case 0x90: {
            const double db = midiGainDb(pb, frame);
            if (db <= -143.9 || held == 255) return;
            const long velocity = std::min(127L, std::lround(double(e.bytes[2]) * std::pow(10.0, db / 20.0)));
            if (velocity < 1) return; // too quiet to sound: the note (and its note-off) is left out
            sendMidi(pb, status, e.bytes[1], uint8_t(velocity), frame);
            ++held;
            return;
        }
        case 0x80:
            if (held == 0) return; // its note-on was left out
            sendMidi(pb, status, e.bytes[1], e.bytes[2], frame);
            --held;
            return;
        case 0xB0:
            if (e.bytes[1] == 64)
                pb.sustained = e.bytes[2] >= 64 ? uint16_t(pb.sustained | (1u << channel))
                                                : uint16_t(pb.sustained & ~(1u << channel));
            break;
        case 0xE0:
            pb.bent = (e.bytes[1] == 0 && e.bytes[2] == 64) ? uint16_t(pb.bent & ~(1u << channel))
                                                            : uint16_t(pb.bent | (1u << channel));
            break;
        default:
            break;
        }
        sendMidi(pb, status, e.bytes[1], e.bytes[2], frame);
    }

    // Releases everything the playback holds at its stop frame.
    void releaseMidi(MidiPlayback& pb) {
        const int64_t at = pb.stopFrame;
        for (size_t i = 0; i < pb.held.size(); ++i) {
            for (; pb.held[i] > 0; --pb.held[i]) {
                sendMidi(pb, uint8_t(0x80 | (i / 128)), uint8_t(i % 128), 0, at);
                ++stats.midiNotesCut;
            }
        }
        for (uint8_t ch = 0; ch < 16; ++ch) {
            if (pb.sustained & (1u << ch)) sendMidi(pb, uint8_t(0xB0 | ch), 64, 0, at);
            if (pb.bent & (1u << ch)) sendMidi(pb, uint8_t(0xE0 | ch), 0, 64, at);
        }
    }

    // Everything due at `frame`, playbacks in creation order; finished playbacks are dropped.
    void stepMidi(int64_t frame) {
        for (MidiPlayback& pb : midiPlays) {
            if (pb.nextFrame != frame) continue;
            while (pb.cursor < pb.clip->events.size() && frame < pb.stopFrame &&
                   eventFrame(pb, pb.cursor) == frame)
                midiEvent(pb, pb.clip->events[pb.cursor++], frame);
            if (frame >= pb.stopFrame) {
                releaseMidi(pb);
                pb.nextFrame = kNever;
                pb.clip = nullptr;
            } else {
                scheduleMidi(pb);
            }
        }
        midiPlays.erase(std::remove_if(midiPlays.begin(), midiPlays.end(),
                                       [](const MidiPlayback& pb) { return pb.clip == nullptr; }),
                        midiPlays.end());
    }

    Instance silence(int64_t frame) {
        Instance inst;
        inst.cue = -1;
        inst.syncFrame = inst.firstVoiceFrame = inst.exitFrame = inst.endFrame = frame;
        return inst;
    }

    void cancel(Instance& inst, int64_t at) {
        for (uint32_t id : inst.midi)
            stopMidi(id, at);
        for (const StemVoice& sv : inst.stems) {
            for (LiveVoice& lv : live)
                if (lv.voice == sv.voice) {
                    out->stop(sv.voice, {}, std::max(at, lv.startFrame));
                    ++stats.commands;
                    lv.endFrame = std::max(at, lv.startFrame);
                }
        }
    }

    // Cancels the queued instances that have not started to sound by `at`; returns the one that will
    // govern the music at `at` (the last kept), or null when nothing plays.
    Instance* governing(int64_t at, bool cancelUncommitted) {
        if (cancelUncommitted) {
            size_t keep = 0;
            while (keep < upcoming.size() && upcoming[keep].cue >= 0 && upcoming[keep].firstVoiceFrame < at)
                ++keep;
            for (size_t i = keep; i < upcoming.size(); ++i)
                cancel(upcoming[i], at);
            upcoming.erase(upcoming.begin() + long(keep), upcoming.end());
            if (keep > 0) return &upcoming.back();
        } else {
            for (auto it = upcoming.rbegin(); it != upcoming.rend(); ++it)
                if (it->syncFrame <= at) return it->cue >= 0 ? &*it : nullptr;
        }
        return hasCurrent ? &current : nullptr;
    }

    // The first sync point of `inst` at or after `from`, clamped to its exit marker (always a sync point).
    int64_t syncFrame(const Instance& inst, ExitSync sync, int everyBars, const std::string& marker,
                      int64_t from, int64_t request) const {
        const Cue& cue = cueAt(inst.cue);
        int64_t frame = from;
        switch (sync) {
        case ExitSync::Immediate:
            frame = request;
            break;
        case ExitSync::NextGrid:
            frame = inst.clock.nextGridFrame(from, cue.gridBeats, 0.0);
            break;
        case ExitSync::NextBeat:
            frame = inst.clock.nextBeatFrame(from);
            break;
        case ExitSync::NextBar:
            frame = inst.clock.nextBarFrame(from, 1);
            break;
        case ExitSync::NextBars:
            frame = inst.clock.nextBarFrame(from, everyBars);
            break;
        case ExitSync::NextMarker:
        case ExitSync::NamedMarker: {
            frame = kNever;
            for (const CueMarker& m : cue.markers) {
                if (sync == ExitSync::NamedMarker && m.name != marker) continue;
                const int64_t f = inst.clock.frameOfBeat(m.beat);
                if (f >= from) {
                    frame = f;
                    break;
                }
            }
            break;
        }
        case ExitSync::ExitMarker:
            frame = std::max(inst.exitFrame, request);
            break;
        case ExitSync::CueEnd:
            return std::max(inst.endFrame, request);
        }
        if (frame > inst.exitFrame && inst.exitFrame >= request) frame = inst.exitFrame;
        return std::max(frame, request);
    }

    // ---- selection ----------------------------------------------------------------------------------
    int pickNext(int64_t at) {
        if (forcedCue >= 0) {
            const int cue = forcedCue;
            forcedCue = -1;
            // The innermost container of the category that holds the cue hears of it, as if it had
            // picked it (avoid-last, shuffle bag); a cue of no such container enters the global history.
            std::vector<int> levels; // innermost first; the root when nothing is pushed yet
            for (size_t level = stack.size(); level-- > 0;)
                levels.push_back(stack[level].container);
            if (levels.empty() && categoryRoot >= 0) levels.push_back(categoryRoot);
            for (const int c : levels) {
                const Container& container = score->containers[size_t(c)];
                for (size_t i = 0; i < container.children.size(); ++i)
                    if (!container.children[i].isContainer && container.children[i].index == cue) {
                        selectors[size_t(c)].noteExternal(int(i), at);
                        return cue;
                    }
            }
            globalHistory.push(uint32_t(cue));
            return cue;
        }
        if (categoryRoot < 0) return -1;
        const double intensity = intensityAt(at);
        std::vector<uint8_t> mask;
        for (int guard = 0; guard < 64; ++guard) {
            if (stack.empty()) stack.push_back({categoryRoot, -1});
            PlaylistFrame& top = stack.back();
            if (top.remaining == 0) {
                stack.pop_back();
                continue;
            }
            const Container& container = score->containers[size_t(top.container)];
            mask.assign(container.children.size(), 1);
            for (size_t i = 0; i < container.children.size(); ++i) {
                const ContainerChild& ch = container.children[i];
                if (ch.isContainer) continue;
                const Cue& cue = cueAt(ch.index);
                mask[i] = intensity >= cue.intensityMin - 1e-12 && intensity <= cue.intensityMax + 1e-12;
            }
            const int child = selectors[size_t(top.container)].pick(random, at, &mask);
            if (child < 0) return -1;
            if (recordingPicks) picks.push_back({top.container, child, at});
            if (top.remaining > 0) --top.remaining;
            const ContainerChild& ch = container.children[size_t(child)];
            if (!ch.isContainer) return ch.index;
            const Container& inner = score->containers[size_t(ch.index)];
            const int count = inner.loopCount == 0 ? -1
                              : inner.selector.mode == SelectionMode::Sequence
                                  ? inner.loopCount * int(inner.children.size())
                                  : inner.loopCount;
            stack.push_back({ch.index, count});
        }
        return -1;
    }

    const TransitionRule* findRule(int fromCue, int toCue) const {
        auto score1 = [&](const RuleMatch& m, int cue) -> int {
            switch (m.kind) {
            case RuleMatch::Kind::Any:
                return 0;
            case RuleMatch::Kind::Category: {
                const auto& cats = cueAt(cue).categories;
                return std::find(cats.begin(), cats.end(), m.name) != cats.end() ? 1 : -1;
            }
            case RuleMatch::Kind::Cue:
                return cueAt(cue).id == m.name ? 2 : -1;
            }
            return -1;
        };
        const TransitionRule* best = nullptr;
        int bestScore = -1;
        for (const TransitionRule& rule : score->transitions) {
            const int f = score1(rule.from, fromCue), t = score1(rule.to, toCue);
            if (f < 0 || t < 0) continue;
            const int s = f * 3 + t; // the source is more specific than the destination: cue>category>any
            if (s > bestScore) bestScore = s, best = &rule;
        }
        return best;
    }

    // ---- actions ------------------------------------------------------------------------------------
    void startFresh(int cue, int64_t at) {
        const int64_t sync = at + pickupFrames[size_t(cue)];
        upcoming.push_back(makeInstance(cue, sync, 0.0, true, at, 0, {}));
    }

    void transition(int64_t at, int destination) {
        Instance* from = governing(at, true);
        if (!from) {
            if (!upcoming.empty() && upcoming.back().cue < 0) upcoming.pop_back();
            startFresh(destination, at);
            return;
        }
        const TransitionRule fallback{};
        const TransitionRule* found = findRule(from->cue, destination);
        const TransitionRule& rule = found ? *found : fallback;
        const int entering = rule.bridge >= 0 ? rule.bridge : destination;
        const Cue& dest = cueAt(destination);
        double startBeat = 0.0;
        switch (rule.entry) {
        case EntryMode::EntryMarker:
            break;
        case EntryMode::SameBeat:
            break; // resolved at the sync point below
        case EntryMode::NamedMarker:
            for (const CueMarker& m : dest.markers)
                if (m.name == rule.entryMarker) {
                    startBeat = m.beat;
                    break;
                }
            break;
        case EntryMode::LastExit:
            startBeat = std::max(0.0, lastExitBeat[size_t(destination)]);
            break;
        }
        // A pickup plays only when entering at the entry marker (or a bridge), and not on immediate exits.
        const bool atEntry = rule.bridge >= 0 || rule.entry == EntryMode::EntryMarker ||
                             (rule.entry == EntryMode::LastExit && startBeat == 0.0);
        const bool withPickup = rule.exit != ExitSync::Immediate && atEntry;
        const int64_t lead = withPickup ? pickupFrames[size_t(entering)] : 0;
        int64_t sync;
        bool alreadyLeaving = from->cutFrame >= 0;
        if (alreadyLeaving) {
            sync = from->cutFrame;
        } else {
            int64_t earliest = at + lead;
            if (from != &current)
                earliest = std::max(earliest, from->syncFrame + (rule.exit == ExitSync::Immediate ? 0 : 1));
            sync = syncFrame(*from, rule.exit, rule.everyBars, rule.exitMarker, earliest,
                             std::max(at, from != &current ? from->syncFrame : at));
        }
        if (rule.bridge < 0 && rule.entry == EntryMode::SameBeat) {
            const double length = dest.exitBeats;
            const double phase = from->clock.beatAt(sync) - 0.0;
            startBeat = std::fmod(std::max(0.0, phase), length);
            if (startBeat > length - 1e-9) startBeat = 0.0;
        }
        // Leave `from`: fade it (or cut it) at the sync point; at the exit marker or the end its tail plays.
        if (!alreadyLeaving) {
            from->cutFrame = sync;
            const int64_t fadeStart =
                std::max(at, sync + offsetFrames(from->clock, sync, rule.fadeOut.offset));
            const int64_t fadeLength = lengthFrames(from->clock, fadeStart, rule.fadeOut.length);
            const bool natural = rule.exit == ExitSync::ExitMarker || rule.exit == ExitSync::CueEnd;
            for (const StemVoice& sv : from->stems) {
                if (fadeLength > 0)
                    out->stop(sv.voice, Fade{fadeLength, rule.fadeOut.curve}, fadeStart);
                else if (!natural)
                    out->stop(sv.voice, {}, sync);
                else
                    continue;
                ++stats.commands;
            }
            for (uint32_t id : from->midi) {
                if (fadeLength > 0)
                    stopMidi(id, fadeStart + fadeLength);
                else if (!natural)
                    stopMidi(id, sync);
            }
            // Where it was left, for a later "last_exit" entry (none when left at or after its exit).
            const double pos = from->clock.beatAt(sync);
            const double len = cueAt(from->cue).exitBeats;
            lastExitBeat[size_t(from->cue)] = pos < len - 1e-9 ? std::max(0.0, pos) : -1.0;
        }
        const int64_t fadeInStart = std::max(at, sync + offsetFrames(from->clock, sync, rule.fadeIn.offset));
        const int64_t fadeInLength = lengthFrames(from->clock, fadeInStart, rule.fadeIn.length);
        Instance next = makeInstance(entering, sync, rule.bridge >= 0 ? 0.0 : startBeat, withPickup, at,
                                     fadeInStart, Fade{fadeInLength, rule.fadeIn.curve});
        next.transitionFrom = cueAt(from->cue).id;
        MusicEvent e{MusicEventType::TransitionScheduled,
                     sync,
                     at,
                     cueAt(destination).id,
                     cueAt(from->cue).id,
                     rule.pointer};
        emit(e);
        ++stats.transitions;
        if (rule.bridge >= 0) {
            const int64_t bridgeExit = next.exitFrame;
            upcoming.push_back(std::move(next));
            Instance& bridge = upcoming.back();
            bridge.repeatsLeft = 1;
            bridge.cutFrame = bridgeExit;
            Instance after = makeInstance(destination, bridgeExit, 0.0, true, at, 0, {});
            after.transitionFrom = cueAt(entering).id;
            upcoming.push_back(std::move(after));
        } else {
            upcoming.push_back(std::move(next));
        }
    }

    void applyAction(const ScriptAction& a, int64_t at) {
        switch (a.type) {
        case ActionType::SetCategory: {
            if (a.name == category && (hasCurrent || !upcoming.empty())) return;
            category = a.name;
            categoryRoot = score->findCategory(a.name);
            stack.clear();
            MusicEvent e{MusicEventType::CategoryChanged, at, at};
            e.name = a.name;
            emit(e);
            const int cue = pickNext(at);
            if (cue >= 0) transition(at, cue);
            break;
        }
        case ActionType::SetIntensity:
            intensityFrom = intensityAt(at);
            intensityTo = std::clamp(a.value, 0.0, 1.0);
            intensityStart = at;
            intensityLength = std::max<int64_t>(0, a.rampFrames);
            nextTick = at;
            ticksUntil = at + intensityLength;
            break;
        case ActionType::Stinger:
            playStinger(score->findStinger(a.name), at);
            break;
        case ActionType::OverridePick:
            forcedCue = score->findCue(a.name);
            break;
        case ActionType::Stop: {
            Instance* from = governing(at, true);
            int64_t sync = at;
            if (from && from->cutFrame >= 0)
                sync = from->cutFrame;
            else if (from)
                sync = syncFrame(*from, a.sync, 1, "", at, at);
            const MusicClock clock =
                from ? from->clock : MusicClock(TempoMap::constant(120.0), MeterMap{}, rate(), at, 0.0);
            const int64_t fadeStart = std::max(at, sync + offsetFrames(clock, sync, a.fade.offset));
            const int64_t fadeLength = lengthFrames(clock, fadeStart, a.fade.length);
            for (LiveVoice& lv : live) {
                if (lv.endFrame <= fadeStart) continue;
                out->stop(lv.voice, Fade{fadeLength, a.fade.curve}, std::max(fadeStart, lv.startFrame));
                ++stats.commands;
                lv.endFrame = std::max(fadeStart, lv.startFrame) + fadeLength;
            }
            std::vector<uint32_t> ids;
            for (const MidiPlayback& pb : midiPlays)
                ids.push_back(pb.id);
            for (uint32_t id : ids)
                stopMidi(id, fadeStart + fadeLength);
            if (from) from->cutFrame = sync;
            upcoming.push_back(silence(sync));
            categoryRoot = -1;
            category.clear();
            stack.clear();
            stopEndFrame = std::max(stopEndFrame, fadeStart + fadeLength);
            break;
        }
        }
    }

    void playStinger(int index, int64_t at) {
        if (index < 0) return;
        const Stinger& s = score->stingers[size_t(index)];
        const int64_t cooldown = int64_t(std::llround(s.cooldownSeconds * rate()));
        MusicEvent e{MusicEventType::StingerRejected, at, at, s.id};
        if (stingerLastSync[size_t(index)] >= 0 && at < stingerLastSync[size_t(index)] + cooldown) {
            emit(e);
            ++stats.stingersRejected;
            return;
        }
        const Instance* inst = governing(at, false);
        const int64_t lead = pickupFrames[size_t(s.cue)];
        int64_t sync = at + lead;
        if (inst && inst->cue >= 0 && s.sync != StingerSync::Immediate) {
            const ExitSync kind = s.sync == StingerSync::NextGrid   ? ExitSync::NextGrid
                                  : s.sync == StingerSync::NextBeat ? ExitSync::NextBeat
                                  : s.sync == StingerSync::NextBar  ? ExitSync::NextBar
                                                                    : ExitSync::NextMarker;
            sync = syncFrame(*inst, kind, 1, "", at + lead, at);
            // Policy: never past the point where the next cue takes over; it moves to that boundary.
            int64_t boundary = inst->cutFrame >= 0 ? inst->cutFrame : inst->exitFrame;
            for (const Instance& u : upcoming)
                if (u.syncFrame > at) {
                    boundary = std::min(boundary, u.syncFrame);
                    break;
                }
            if (boundary >= at) sync = std::min(sync, boundary);
        } else if (s.sync == StingerSync::Immediate) {
            sync = at;
        }
        const BusHandle bus = stingerBuses[size_t(index)];
        Instance one =
            makeInstance(s.cue, sync, 0.0, s.sync != StingerSync::Immediate, at, 0, {}, bus, s.gainDb, true);
        stingerLastSync[size_t(index)] = sync;
        e.type = MusicEventType::StingerScheduled;
        e.frame = sync;
        emit(e);
        stingerEmits.push_back({sync, index});
        ++stats.stingersPlayed;
    }

    // ---- the simulation loop ------------------------------------------------------------------------
    int64_t commitFrame() const {
        if (!hasCurrent || !upcoming.empty() || current.cutFrame >= 0) return kNever;
        return std::max(current.syncFrame, current.exitFrame - lookaheadFrames - maxPickupFrames);
    }

    void becomeCurrent(int64_t at) {
        Instance next = std::move(upcoming.front());
        upcoming.pop_front();
        if (hasCurrent) {
            MusicEvent e{MusicEventType::CueEnd, at, at, cueAt(current.cue).id};
            emit(e);
        }
        hasCurrent = next.cue >= 0;
        if (!hasCurrent) {
            emit(MusicEvent{MusicEventType::Stopped, at, at});
            current = Instance{};
            return;
        }
        current = std::move(next);
        ++stats.cuesStarted;
        MusicEvent e{MusicEventType::CueStart, at, at, cueAt(current.cue).id, current.transitionFrom};
        emit(e);
        if (!current.transitionFrom.empty()) {
            e.type = MusicEventType::TransitionPerformed;
            emit(e);
        }
    }

    void commit(int64_t at) {
        int next = -1;
        int repeats = 0;
        if (current.repeatsLeft == -1 || current.repeatsLeft > 1) {
            next = current.cue;
            repeats = current.repeatsLeft == -1 ? -1 : current.repeatsLeft - 1;
        } else {
            next = pickNext(at);
        }
        if (next < 0) {
            upcoming.push_back(silence(current.exitFrame));
            return;
        }
        Instance inst = makeInstance(next, current.exitFrame, 0.0, true, at, 0, {});
        if (next == current.cue && repeats != 0) inst.repeatsLeft = repeats;
        upcoming.push_back(std::move(inst));
    }

    void beat(int64_t at) {
        const Cue& cue = cueAt(current.cue);
        const BarPosition pos = cue.meter.positionAtBeat(current.nextBeat);
        const bool downbeat = std::fabs(pos.beatInBar) < 1e-9;
        // A cue that takes over on the frame of the beat it replaces (a transition on a bar line) has
        // the same beat again: the music's count and its events move once per frame.
        const bool again = at == lastBeatFrame;
        lastBeatFrame = at;
        if (again) {
        } else if (downbeat) {
            ++musicBar;
            musicBeat = 1;
        } else {
            musicBeat = int(std::floor(pos.beatInBar + 1e-9)) + 1;
        }
        if (config.beatEvents && !again) {
            if (downbeat) emit(MusicEvent{MusicEventType::Bar, at, at, cue.id});
            emit(MusicEvent{MusicEventType::Beat, at, at, cue.id});
        }
        updateStems(current, StemChange::Beat, at, at);
        if (downbeat) updateStems(current, StemChange::Bar, at, at);
        // Script actions written as bar:beat fire on the first beat at or after their position.
        // They go first at this frame, in their order.
        size_t due = 0;
        while (!byBar.empty() && (byBar.front().bar < musicBar ||
                                  (byBar.front().bar == musicBar && byBar.front().beat <= musicBeat))) {
            ScriptAction a = byBar.front();
            byBar.erase(byBar.begin());
            a.frame = at;
            timed.insert(timed.begin() + long(due++), a);
        }
        current.nextBeat += 1.0;
    }

    void advance(int64_t until) {
        for (int64_t guard = 0; guard < (int64_t(1) << 40); ++guard) {
            const int64_t fAction = timed.empty() ? kNever : timed.front().frame;
            const int64_t fBecome = upcoming.empty() ? kNever : upcoming.front().syncFrame;
            const int64_t fCommit = commitFrame();
            const int64_t fBeat = hasCurrent ? current.clock.frameOfBeat(current.nextBeat) : kNever;
            int64_t fMarker = kNever;
            if (hasCurrent && current.nextMarker < cueAt(current.cue).markers.size())
                fMarker = current.clock.frameOfBeat(cueAt(current.cue).markers[current.nextMarker].beat);
            const int64_t fTick = nextTick;
            int64_t fStinger = kNever;
            for (const auto& p : stingerEmits)
                fStinger = std::min(fStinger, p.frame);
            int64_t fMidi = kNever;
            for (const MidiPlayback& pb : midiPlays)
                fMidi = std::min(fMidi, pb.nextFrame);
            // MIDI comes last at a frame, so a transition or stop at that frame is known before notes start.
            const int64_t f = std::min({fAction, fBecome, fCommit, fBeat, fMarker, fTick, fStinger, fMidi});
            if (f >= until) break;
            simFrame = f;
            if (f == fAction) {
                const ScriptAction a = timed.front();
                timed.erase(timed.begin());
                applyAction(a, f);
            } else if (f == fBecome) {
                becomeCurrent(f);
            } else if (f == fCommit) {
                commit(f);
            } else if (f == fBeat) {
                beat(f);
            } else if (f == fMarker) {
                const CueMarker& m = cueAt(current.cue).markers[current.nextMarker++];
                MusicEvent e{MusicEventType::Marker, f, f, cueAt(current.cue).id};
                e.name = m.name;
                emit(e);
            } else if (f == fTick) {
                const int64_t next = (f / tickFrames + 1) * tickFrames;
                if (hasCurrent) updateStems(current, StemChange::Immediate, f, next);
                for (Instance& u : upcoming)
                    updateStems(u, StemChange::Immediate, f, next);
                nextTick = f >= ticksUntil ? kNever : next;
            } else if (f == fStinger) {
                for (size_t i = 0; i < stingerEmits.size(); ++i)
                    if (stingerEmits[i].frame == f) {
                        emit(MusicEvent{MusicEventType::StingerPlayed, f, f,
                                        score->stingers[size_t(stingerEmits[i].stinger)].id});
                        stingerEmits.erase(stingerEmits.begin() + long(i));
                        break;
                    }
            } else {
                stepMidi(f);
            }
        }
        now = std::max(now, until);
        simFrame = now;
        // Forget voices that have ended.
        live.erase(
            std::remove_if(live.begin(), live.end(), [&](const LiveVoice& v) { return v.endFrame < now; }),
            live.end());
        if (!hasCurrent && upcoming.empty()) byBar.clear();
    }

    void addAction(ScriptAction a) {
        if (a.frame < 0 && a.bar > 0) {
            // By position, then in the order given: an earlier bar never waits behind a later one.
            const auto it = std::upper_bound(byBar.begin(), byBar.end(), a,
                                             [](const ScriptAction& x, const ScriptAction& y) {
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
};

Result<std::unique_ptr<MusicEngine>> MusicEngine::create(std::shared_ptr<const Score> score,
                                                         const MusicEngineConfig& config,
                                                         std::map<std::string, MusicSound> sounds,
                                                         std::map<std::string, BusHandle> buses,
                                                         MusicOutput& output) {
    if (!score) return makeError(ErrorCode::InvalidArgument, "music engine: no score");
    if (config.sampleRate < 8000 || config.sampleRate > 192000)
        return makeError(ErrorCode::InvalidArgument, "music engine: sample rate out of 8000..192000");
    auto impl = std::make_unique<Impl>();
    impl->score = score;
    impl->config = config;
    impl->out = &output;
    impl->random = SeededRandom(config.seed);
    impl->lookaheadFrames = int64_t(std::llround(config.lookaheadSeconds * config.sampleRate));
    impl->tickFrames = std::max(1, config.sampleRate / 100);
    auto busOf = [&](const std::string& id) -> BusHandle {
        const auto it = buses.find(id.empty() ? "master" : id);
        return it == buses.end() ? BusHandle{} : it->second;
    };
    for (const Cue& cue : score->cues) {
        std::vector<MusicSound> stemSounds;
        std::vector<BusHandle> stemBuses;
        std::vector<int> stemInserts;
        for (const Stem& stem : cue.stems) {
            stemInserts.push_back(stem.instrument.insert);
            if (stem.midi) { // no sound: its events go to the instrument
                stemSounds.push_back(MusicSound{});
                stemBuses.push_back(busOf(stem.instrument.bus));
                continue;
            }
            const auto it = sounds.find(stem.sound);
            if (it == sounds.end())
                return makeError(ErrorCode::NotFound,
                                 "music engine: cue '" + cue.id + "': unknown sound '" + stem.sound + "'");
            stemSounds.push_back(it->second);
            stemBuses.push_back(busOf(stem.bus.empty() ? score->bus : stem.bus));
        }
        impl->stemSounds.push_back(stemSounds);
        impl->stemBuses.push_back(stemBuses);
        impl->stemInserts.push_back(stemInserts);
        const MusicClock clock(cue.tempo, cue.meter, config.sampleRate, 0, 0.0);
        const int64_t pickup = -clock.frameOfBeat(-cue.pickupBeats);
        impl->pickupFrames.push_back(pickup);
    }
    for (const Stinger& s : score->stingers)
        impl->stingerBuses.push_back(busOf(s.bus.empty() ? score->stingerBus : s.bus));
    for (size_t i = 0; i < score->cues.size(); ++i) {
        bool isStinger = false;
        for (const Stinger& s : score->stingers)
            isStinger = isStinger || s.cue == int(i);
        if (!isStinger) impl->maxPickupFrames = std::max(impl->maxPickupFrames, impl->pickupFrames[i]);
    }
    impl->selectors.reserve(score->containers.size());
    for (const Container& c : score->containers) {
        std::vector<SelectorItem> items;
        for (const ContainerChild& ch : c.children)
            items.push_back(
                {ch.isContainer ? (kContainerKeyBit | uint32_t(ch.index)) : uint32_t(ch.index), ch.weight});
        impl->selectors.emplace_back(c.selector, items,
                                     c.scope == RepetitionScope::Global ? &impl->globalHistory : nullptr);
    }
    impl->lastExitBeat.assign(score->cues.size(), -1.0);
    impl->stingerLastSync.assign(score->stingers.size(), -1);
    impl->intensityFrom = impl->intensityTo = score->initialIntensity;
    auto engine = std::unique_ptr<MusicEngine>(new MusicEngine(std::move(impl)));
    engine->setScript(score->script);
    if (!score->initialCategory.empty()) {
        ScriptAction a;
        a.type = ActionType::SetCategory;
        a.name = score->initialCategory;
        a.frame = 0;
        engine->m_impl->timed.insert(engine->m_impl->timed.begin(), a);
    }
    return engine;
}

MusicEngine::MusicEngine(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
MusicEngine::~MusicEngine() = default;

void MusicEngine::setCategory(const std::string& category, int64_t atFrame) {
    ScriptAction a;
    a.type = ActionType::SetCategory;
    a.name = category;
    a.frame = atFrame;
    m_impl->addAction(a);
}

void MusicEngine::setIntensity(double intensity, int64_t rampFrames, int64_t atFrame) {
    ScriptAction a;
    a.type = ActionType::SetIntensity;
    a.value = intensity;
    a.rampFrames = rampFrames;
    a.frame = atFrame;
    m_impl->addAction(a);
}

void MusicEngine::triggerStinger(const std::string& stinger, int64_t atFrame) {
    ScriptAction a;
    a.type = ActionType::Stinger;
    a.name = stinger;
    a.frame = atFrame;
    m_impl->addAction(a);
}

void MusicEngine::stop(const MusicFade& fade, ExitSync sync, int64_t atFrame) {
    ScriptAction a;
    a.type = ActionType::Stop;
    a.fade = fade;
    a.sync = sync;
    a.frame = atFrame;
    m_impl->addAction(a);
}

void MusicEngine::overrideNextPick(const std::string& cue, int64_t atFrame) {
    ScriptAction a;
    a.type = ActionType::OverridePick;
    a.name = cue;
    a.frame = atFrame;
    m_impl->addAction(a);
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
    std::vector<MusicEvent> out;
    out.swap(m_impl->events);
    return out;
}

bool MusicEngine::finished() const {
    const Impl& m = *m_impl;
    return !m.hasCurrent && m.upcoming.empty() && m.timed.empty() && m.byBar.empty() && m.midiPlays.empty() &&
           m.now >= m.stopEndFrame;
}

int64_t MusicEngine::now() const {
    return m_impl->now;
}

int64_t MusicEngine::nextBeatFrame(int64_t frame) const {
    return m_impl->hasCurrent ? m_impl->current.clock.nextBeatFrame(frame) : frame;
}
int64_t MusicEngine::nextBarFrame(int64_t frame) const {
    return m_impl->hasCurrent ? m_impl->current.clock.nextBarFrame(frame, 1) : frame;
}
int64_t MusicEngine::nextGridFrame(int64_t frame) const {
    if (!m_impl->hasCurrent) return frame;
    return m_impl->current.clock.nextGridFrame(frame, m_impl->cueAt(m_impl->current.cue).gridBeats, 0.0);
}
std::string MusicEngine::currentKey() const {
    return m_impl->hasCurrent ? m_impl->cueAt(m_impl->current.cue).key : std::string();
}
std::string MusicEngine::currentCue() const {
    return m_impl->hasCurrent ? m_impl->cueAt(m_impl->current.cue).id : std::string();
}
std::string MusicEngine::currentCategory() const {
    return m_impl->category;
}
double MusicEngine::intensityAt(int64_t frame) const {
    return m_impl->intensityAt(frame);
}
const MusicClock* MusicEngine::currentClock() const {
    return m_impl->hasCurrent ? &m_impl->current.clock : nullptr;
}
const Score& MusicEngine::score() const {
    return *m_impl->score;
}
MusicStats MusicEngine::stats() const {
    return m_impl->stats;
}
int64_t MusicEngine::musicBars() const {
    return m_impl->musicBar;
}
void MusicEngine::recordPicks(bool enabled) {
    m_impl->recordingPicks = enabled;
}
const std::vector<PickRecord>& MusicEngine::picks() const {
    return m_impl->picks;
}

} // namespace segue::music
