// BankPlayer: voice limits and stealing, one-shots and spins.
//
// Threads: [control] only.
#include "banks/BankPlayerImpl.h"
#include "segue/music/loops/LoopMetadata.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

void BankPlayer::Impl::prune(int64_t frame) {
    voices.erase(std::remove_if(voices.begin(), voices.end(),
                                [frame](const ActiveVoice& v) { return v.endFrame <= frame; }),
                 voices.end());
}

int BankPlayer::Impl::chooseVictim(StealPolicy policy, int bank, int group, int priority, int64_t frame,
                                   int exclude) const {
    if (policy == StealPolicy::Reject) return -1;
    int best = -1;
    double bestScore = 0.0;
    for (int i = 0; i < int(voices.size()); ++i) {
        const ActiveVoice& v = voices[size_t(i)];
        if (i == exclude || v.endFrame <= frame) continue;
        if (bank >= 0 ? v.bank != bank : v.group != group) continue;
        if (v.priority > priority) continue; // a voice that matters more is never taken
        double score = 0.0;                  // smallest is taken
        switch (policy) {
        case StealPolicy::Oldest:
            score = double(v.order);
            break;
        case StealPolicy::Quietest: {
            // Level estimate: the play gain, decaying 40 dB over the one-shot's length (a spin holds).
            double level = v.gainDb;
            if (!v.spin && v.endFrame > v.startFrame)
                level -= 40.0 * double(frame - v.startFrame) / double(v.endFrame - v.startFrame);
            score = level * 1e12 + double(v.order);
            break;
        }
        case StealPolicy::LowestPriority:
            score = double(v.priority) * 1e15 + double(v.order);
            break;
        case StealPolicy::Reject:
            break;
        }
        if (best < 0 || score < bestScore) best = i, bestScore = score;
    }
    return best;
}

bool BankPlayer::Impl::makeRoom(int bank, int64_t frame) {
    prune(frame);
    const BankDesc& desc = *banks[size_t(bank)].desc;
    int bankVictim = -1;
    if (desc.maxVoices > 0) {
        int count = 0;
        for (const auto& v : voices)
            count += v.bank == bank ? 1 : 0;
        if (count >= desc.maxVoices) {
            bankVictim = chooseVictim(desc.steal, bank, -1, desc.priority, frame, -1);
            if (bankVictim < 0) return false;
        }
    }
    int groupVictim = -1;
    if (desc.group >= 0) {
        const BankGroup& group = set->groups[size_t(desc.group)];
        if (group.maxVoices > 0) {
            int count = 0;
            for (const auto& v : voices)
                count += v.group == desc.group ? 1 : 0;
            if (bankVictim >= 0) --count;
            if (count >= group.maxVoices) {
                groupVictim = chooseVictim(group.steal, -1, desc.group, desc.priority, frame, bankVictim);
                if (groupVictim < 0) return false;
            }
        }
    }
    // Steal the higher index first so the lower one stays valid.
    if (groupVictim > bankVictim) {
        steal(groupVictim, frame);
        if (bankVictim >= 0) steal(bankVictim, frame);
    } else {
        if (bankVictim >= 0) steal(bankVictim, frame);
        if (groupVictim >= 0) steal(groupVictim, frame);
    }
    return true;
}

void BankPlayer::Impl::steal(int index, int64_t frame) {
    const ActiveVoice victim = voices[size_t(index)];
    voices.erase(voices.begin() + index);
    BankRuntime& runtime = banks[size_t(victim.bank)];
    const Fade fade{runtime.desc->stealFadeFrames, FadeCurve::Linear};
    for (int i = 0; i < victim.voiceCount; ++i) {
        // A part that has not started yet is cancelled on its first frame, without a fade.
        if (victim.voiceStartFrames[i] >= frame)
            output->stop(victim.voices[i], Fade{}, victim.voiceStartFrames[i]);
        else
            output->stop(victim.voices[i], fade, frame);
    }
    ++runtime.stats.stolen;
    if (victim.spin) {
        auto found = runtime.emitters.find(victim.emitter);
        if (found != runtime.emitters.end() && found->second.spin.active &&
            found->second.spin.voiceOrder == victim.order) {
            found->second.spin.active = false;
            --activeSpins;
        }
    }
}

int64_t BankPlayer::Impl::engineFrames(const SoundRef& sound, double pitchSemitones) const {
    // Source frames advance by ratio x sourceRate / engineRate per engine frame.
    const double step = semitonesToRatio(pitchSemitones) * double(sound.sampleRate) / double(set->sampleRate);
    return std::max<int64_t>(1, int64_t(std::ceil(double(sound.frames) / step - 1e-9)));
}

double BankPlayer::Impl::draw(const UniformRange& range) {
    const double x = random.nextUnit();
    return range.minValue + (range.maxValue - range.minValue) * x;
}

void BankPlayer::Impl::log(const BankPlay& play) {
    if (!config.recordPlays) return;
    if (plays.size() >= config.playLogCapacity) {
        ++playsNotLogged;
        return;
    }
    plays.push_back(play);
}

bool BankPlayer::Impl::playOneShot(int bank, uint32_t emitter, int64_t frame, int64_t requestFrame) {
    BankRuntime& runtime = banks[size_t(bank)];
    const BankDesc& desc = *runtime.desc;
    SelectionStream& stream = streamFor(bank, emitter);
    const int index = pick(stream, frame);
    if (index < 0) return false;
    notePick(runtime, stream, index, true);
    const BankVariation& variation = desc.variations[size_t(index)];
    // Fixed draw order: pitch, gain, offset, pan.
    double pitch = draw(desc.pitchSemitones);
    const double gainDb = desc.baseGainDb + variation.gainDb + draw(desc.gainDb);
    const double offsetSeconds = draw(desc.offsetSeconds);
    const double pan = std::clamp(draw(desc.pan), -1.0, 1.0);
    if (desc.transpose == BankTranspose::ToKey && variation.rootNote >= 0)
        pitch += transposeToKeySemitones(variation.rootNote, clock->currentKey());
    const int64_t offsetFrames = std::clamp<int64_t>(std::llround(offsetSeconds * variation.sound.sampleRate),
                                                     0, std::max<int64_t>(0, variation.sound.frames - 1));
    PlayParams params;
    params.bus = desc.bus;
    params.gainDb = gainDb;
    params.pan = pan;
    params.pitchSemitones = pitch;
    params.offsetFrames = offsetFrames;
    params.startFrame = frame;
    params.priority = desc.priority;
    const VoiceHandle voice = output->play(variation.sound.handle, params);
    SoundRef remaining = variation.sound;
    remaining.frames = std::max<int64_t>(1, variation.sound.frames - offsetFrames);
    const int64_t endFrame = frame + engineFrames(remaining, pitch);
    ActiveVoice active;
    active.voices[0] = voice;
    active.voiceStartFrames[0] = frame;
    active.voiceCount = 1;
    active.bank = bank;
    active.group = desc.group;
    active.emitter = emitter;
    active.startFrame = frame;
    active.endFrame = endFrame;
    active.priority = desc.priority;
    active.gainDb = gainDb;
    active.order = nextVoiceOrder++;
    voices.push_back(active);
    ++runtime.stats.plays;
    int count = 0;
    for (const auto& v : voices)
        count += v.bank == bank ? 1 : 0;
    runtime.stats.peakVoices = std::max(runtime.stats.peakVoices, count);
    log(BankPlay{.bank = bank,
                 .emitter = emitter,
                 .variation = index,
                 .part = BankPart::OneShot,
                 .requestFrame = requestFrame,
                 .startFrame = frame,
                 .endFrame = endFrame,
                 .pitchSemitones = pitch,
                 .gainDb = gainDb,
                 .pan = pan,
                 .offsetFrames = offsetFrames,
                 .voice = voice});
    return true;
}

void BankPlayer::Impl::startSpin(int bank, uint32_t emitter, int64_t frame, int64_t requestFrame) {
    BankRuntime& runtime = banks[size_t(bank)];
    const BankDesc& desc = *runtime.desc;
    Spin& spin = runtime.emitters[emitter].spin;
    // One draw per part set, fixed order: pitch, gain, pan. No start offset (joins are exact).
    const double pitch = draw(desc.pitchSemitones);
    const double gainDb = desc.baseGainDb + draw(desc.gainDb);
    const double pan = std::clamp(draw(desc.pan), -1.0, 1.0);
    PlayParams params;
    params.bus = desc.bus;
    params.gainDb = gainDb;
    params.pan = pan;
    params.pitchSemitones = pitch;
    params.priority = desc.priority;
    spin = Spin{};
    spin.active = true;
    spin.params = params;
    ActiveVoice active;
    int64_t loopStart = frame;
    if (desc.parts.start.handle.valid()) {
        const int64_t startFrames = engineFrames(desc.parts.start, pitch);
        PlayParams p = params;
        p.startFrame = frame;
        spin.start = output->play(desc.parts.start.handle, p);
        active.voiceStartFrames[active.voiceCount] = frame;
        active.voices[active.voiceCount++] = spin.start;
        log(BankPlay{.bank = bank,
                     .emitter = emitter,
                     .part = BankPart::Start,
                     .requestFrame = requestFrame,
                     .startFrame = frame,
                     .endFrame = frame + startFrames,
                     .pitchSemitones = pitch,
                     .gainDb = gainDb,
                     .pan = pan,
                     .voice = spin.start});
        loopStart = frame + startFrames;
    }
    spin.loopStartFrame = loopStart;
    spin.periodFrames = engineFrames(desc.parts.loop, pitch);
    spin.stopFrames = desc.parts.stop.handle.valid() ? engineFrames(desc.parts.stop, pitch) : 0;
    PlayParams p = params;
    p.startFrame = loopStart;
    p.loop = LoopMode::Loop;
    spin.loop = output->play(desc.parts.loop.handle, p);
    active.voiceStartFrames[active.voiceCount] = loopStart;
    active.voices[active.voiceCount++] = spin.loop;
    log(BankPlay{.bank = bank,
                 .emitter = emitter,
                 .part = BankPart::Loop,
                 .requestFrame = requestFrame,
                 .startFrame = loopStart,
                 .endFrame = kForeverFrames,
                 .pitchSemitones = pitch,
                 .gainDb = gainDb,
                 .pan = pan,
                 .voice = spin.loop});
    active.bank = bank;
    active.group = desc.group;
    active.emitter = emitter;
    active.startFrame = frame;
    active.endFrame = kForeverFrames;
    active.priority = desc.priority;
    active.gainDb = gainDb;
    active.order = nextVoiceOrder++;
    active.spin = true;
    spin.voiceOrder = active.order;
    voices.push_back(active);
    ++activeSpins;
    ++runtime.stats.plays;
    int count = 0;
    for (const auto& v : voices)
        count += v.bank == bank ? 1 : 0;
    runtime.stats.peakVoices = std::max(runtime.stats.peakVoices, count);
}

} // namespace segue::music
