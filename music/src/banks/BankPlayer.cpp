// BankPlayer: triggers, the two stages of a trigger, voice limits and stealing, spins and scatterers.
#include "banks/BankPlayerImpl.h"
#include "segue/music/loops/LoopMetadata.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

namespace {

SelectorConfig selectorConfig(const BankDesc& desc) {
    return SelectorConfig{
        .mode = desc.selection, .avoidLastN = desc.avoidLastN, .resetTimeoutFrames = desc.resetTimeoutFrames};
}

std::vector<SelectorItem> selectorItems(const BankDesc& desc) {
    std::vector<SelectorItem> items;
    for (size_t i = 0; i < desc.variations.size(); ++i)
        items.push_back({uint32_t(i), desc.variations[i].weight});
    return items;
}

size_t recentCapacityOf(const BankDesc& desc) {
    // Enough to rebuild the avoid-last-N window and one full bag.
    int64_t copies = 0;
    for (const auto& v : desc.variations)
        copies += std::max<int64_t>(1, std::llround(v.weight));
    return size_t(std::min<int64_t>(RepetitionHistory::kCapacity, desc.avoidLastN + copies + 1));
}

} // namespace

SelectionStream::SelectionStream(const BankDesc& desc)
    : selector(selectorConfig(desc), selectorItems(desc), &history),
      lastPickNumber(desc.variations.size(), -1), recentCapacity(recentCapacityOf(desc)) {
    for (const auto& v : desc.variations)
        copies.push_back(std::max(1, int(std::lround(v.weight))));
    bag = copies;
}

int BankSet::findBank(const std::string& id) const {
    for (size_t i = 0; i < banks.size(); ++i)
        if (banks[i].id == id) return int(i);
    return -1;
}

// ---- creation ------------------------------------------------------------------------------------

BankPlayer::BankPlayer(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
BankPlayer::~BankPlayer() = default;

Result<std::unique_ptr<BankPlayer>> BankPlayer::create(std::shared_ptr<const BankSet> set, BankOutput& output,
                                                       const BankPlayerConfig& config) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (!set) return makeError(ErrorCode::InvalidArgument, "BankPlayer: no bank set");
    for (const auto& bank : set->banks) {
        if (bank.kind != BankKind::MultiPart && bank.variations.empty())
            return makeError(ErrorCode::InvalidArgument,
                             "BankPlayer: bank '" + bank.id + "' has no variations");
        if (bank.kind == BankKind::MultiPart && !bank.parts.loop.handle.valid())
            return makeError(ErrorCode::InvalidArgument,
                             "BankPlayer: bank '" + bank.id + "' has no loop part");
        if (bank.group >= int(set->groups.size()))
            return makeError(ErrorCode::InvalidArgument, "BankPlayer: bank '" + bank.id + "' names no group");
    }
    auto impl = std::make_unique<Impl>();
    impl->set = std::move(set);
    impl->output = &output;
    impl->config = config;
    impl->random = SeededRandom(impl->set->seed);
    impl->clock = std::make_shared<FixedBankClock>(impl->set->clock, impl->set->sampleRate);
    impl->banks.resize(impl->set->banks.size());
    for (size_t i = 0; i < impl->banks.size(); ++i) {
        BankRuntime& runtime = impl->banks[i];
        runtime.desc = &impl->set->banks[i];
        runtime.stats.playsPerVariation.assign(runtime.desc->variations.size(), 0);
        if (runtime.desc->memory == BankMemory::Global && !runtime.desc->variations.empty())
            runtime.stream = std::make_unique<SelectionStream>(*runtime.desc);
    }
    impl->emitterNames.push_back(""); // emitter 0 = the unnamed emitter
    impl->emitterIds[""] = 0;
    return std::unique_ptr<BankPlayer>(new BankPlayer(std::move(impl)));
}

// ---- game API ------------------------------------------------------------------------------------

uint32_t BankPlayer::emitter(const std::string& name) {
    auto [it, inserted] = m_impl->emitterIds.try_emplace(name, uint32_t(m_impl->emitterNames.size()));
    if (inserted) m_impl->emitterNames.push_back(name);
    return it->second;
}

int BankPlayer::findBank(const std::string& id) const {
    return m_impl->set->findBank(id);
}

void BankPlayer::trigger(const std::string& bank, const std::string& emitterName, int64_t atFrame) {
    const int index = findBank(bank);
    if (index < 0) {
        ++m_impl->unknownTriggers;
        return;
    }
    trigger(index, emitter(emitterName), atFrame);
}

void BankPlayer::trigger(int bank, uint32_t emitterId, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (bank < 0 || bank >= int(m_impl->banks.size())) {
        ++m_impl->unknownTriggers;
        return;
    }
    const int64_t frame = std::max(atFrame, m_impl->now);
    ++m_impl->banks[size_t(bank)].stats.triggers;
    m_impl->push(Pending{.frame = frame,
                         .kind = PendingKind::Trigger,
                         .bank = bank,
                         .emitter = emitterId,
                         .requestFrame = frame});
}

void BankPlayer::release(const std::string& bank, const std::string& emitterName, int64_t atFrame) {
    const int index = findBank(bank);
    if (index < 0) {
        ++m_impl->unknownTriggers;
        return;
    }
    release(index, emitter(emitterName), atFrame);
}

void BankPlayer::release(int bank, uint32_t emitterId, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (bank < 0 || bank >= int(m_impl->banks.size())) return;
    const int64_t frame = std::max(atFrame, m_impl->now);
    m_impl->push(Pending{.frame = frame,
                         .kind = PendingKind::Release,
                         .bank = bank,
                         .emitter = emitterId,
                         .requestFrame = frame});
}

void BankPlayer::dispatch(int64_t untilFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    while (!m.pending.empty() && m.pending.top().frame < untilFrame) {
        const Pending p = m.pending.top();
        m.pending.pop();
        m.now = std::max(m.now, p.frame);
        m.handle(p);
    }
    m.now = std::max(m.now, untilFrame);
    m.prune(m.now);
}

int64_t BankPlayer::now() const noexcept {
    return m_impl->now;
}

bool BankPlayer::idle() const noexcept {
    return m_impl->pending.empty() && m_impl->activeSpins == 0 && m_impl->activeScatters == 0;
}

void BankPlayer::setClock(std::shared_ptr<const BankClock> clock) {
    if (clock) m_impl->clock = std::move(clock);
}

const BankClock& BankPlayer::clock() const noexcept {
    return *m_impl->clock;
}

const std::vector<BankPlay>& BankPlayer::plays() const noexcept {
    return m_impl->plays;
}
void BankPlayer::clearPlays() {
    m_impl->plays.clear();
}
void BankPlayer::setRecordPlays(bool enabled) {
    m_impl->config.recordPlays = enabled;
}
int64_t BankPlayer::playsNotLogged() const noexcept {
    return m_impl->playsNotLogged;
}
const BankStats& BankPlayer::stats(int bank) const {
    return m_impl->banks.at(size_t(bank)).stats;
}
int64_t BankPlayer::unknownTriggers() const noexcept {
    return m_impl->unknownTriggers;
}
const BankSet& BankPlayer::set() const noexcept {
    return *m_impl->set;
}

int BankPlayer::activeVoices(int bank, int64_t frame) const {
    int count = 0;
    for (const auto& v : m_impl->voices)
        if (v.bank == bank && v.startFrame <= frame && frame < v.endFrame) ++count;
    return count;
}

int BankPlayer::activeGroupVoices(int group, int64_t frame) const {
    int count = 0;
    for (const auto& v : m_impl->voices)
        if (v.group == group && v.startFrame <= frame && frame < v.endFrame) ++count;
    return count;
}

// ---- the two stages ------------------------------------------------------------------------------

void BankPlayer::Impl::push(Pending p) {
    p.sequence = nextSequence++;
    pending.push(p);
}

void BankPlayer::Impl::handle(const Pending& p) {
    switch (p.kind) {
    case PendingKind::Trigger:
        handleTrigger(p);
        break;
    case PendingKind::Release:
        handleRelease(p);
        break;
    case PendingKind::ScatterSpawn:
        handleSpawn(p);
        break;
    }
}

void BankPlayer::Impl::handleTrigger(Pending p) {
    BankRuntime& runtime = banks[size_t(p.bank)];
    const BankDesc& desc = *runtime.desc;
    const bool wasQueued = p.fromQueue;
    if (p.fromQueue) {
        --runtime.queuedNow;
        p.fromQueue = false;
    }
    if (p.stage == 0) {
        int64_t start = p.frame;
        switch (desc.quantize) {
        case BankQuantize::None:
            break;
        case BankQuantize::Beat:
            start = clock->nextBeatFrame(p.frame);
            break;
        case BankQuantize::Bar:
            start = clock->nextBarFrame(p.frame);
            break;
        case BankQuantize::Grid:
            start = clock->nextGridFrame(p.frame);
            break;
        }
        p.stage = 1;
        if (start > p.frame) {
            p.frame = start;
            push(p);
            return;
        }
    }
    const int64_t frame = p.frame;
    BankEmitterState& emitterState = runtime.emitters[p.emitter];
    // Cooldowns, to the frame: a trigger exactly `cooldownFrames` after the last accepted one plays.
    // A trigger the rate limit queued waits for the cooldown instead of being dropped.
    constexpr int64_t kNever = std::numeric_limits<int64_t>::min();
    int64_t coolFrame = frame;
    if (desc.cooldownFrames > 0 && runtime.lastAcceptFrame != kNever)
        coolFrame = std::max(coolFrame, runtime.lastAcceptFrame + desc.cooldownFrames);
    if (desc.emitterCooldownFrames > 0 && emitterState.lastAcceptFrame != kNever)
        coolFrame = std::max(coolFrame, emitterState.lastAcceptFrame + desc.emitterCooldownFrames);
    if (coolFrame > frame) {
        if (wasQueued) {
            ++runtime.queuedNow;
            push(Pending{.frame = coolFrame,
                         .kind = PendingKind::Trigger,
                         .stage = 0,
                         .fromQueue = true,
                         .bank = p.bank,
                         .emitter = p.emitter,
                         .requestFrame = p.requestFrame});
        } else {
            ++runtime.stats.droppedCooldown;
        }
        return;
    }
    // A running spin or scatterer is not started twice.
    if ((desc.kind == BankKind::MultiPart && emitterState.spin.active) ||
        (desc.kind == BankKind::Scatter && emitterState.scatter.active)) {
        ++runtime.stats.ignored;
        return;
    }
    // Rate limit: at most maxTriggers accepted in any window of windowFrames.
    const RateLimit& rate = desc.rateLimit;
    if (rate.maxTriggers > 0) {
        while (!runtime.acceptFrames.empty() && frame - runtime.acceptFrames.front() >= rate.windowFrames)
            runtime.acceptFrames.pop_front();
        if (int(runtime.acceptFrames.size()) >= rate.maxTriggers) {
            if (rate.overflow == RateOverflow::Queue && runtime.queuedNow < rate.queueCapacity) {
                // The frame at which the oldest trigger that counts leaves the window; if another queued
                // trigger takes that place first, this one is queued again then.
                const int64_t when =
                    runtime.acceptFrames[runtime.acceptFrames.size() - size_t(rate.maxTriggers)] +
                    rate.windowFrames;
                ++runtime.queuedNow;
                if (!wasQueued) ++runtime.stats.queued; // a trigger counts once, however often it waits
                push(Pending{.frame = std::max(when, frame + 1),
                             .kind = PendingKind::Trigger,
                             .stage = 0,
                             .fromQueue = true,
                             .bank = p.bank,
                             .emitter = p.emitter,
                             .requestFrame = p.requestFrame});
            } else {
                ++runtime.stats.droppedRate;
            }
            return;
        }
    }
    if (!makeRoom(p.bank, frame)) {
        ++runtime.stats.rejected;
        return;
    }
    if (desc.kind == BankKind::OneShot) {
        if (!playOneShot(p.bank, p.emitter, frame, p.requestFrame)) return;
    } else if (desc.kind == BankKind::MultiPart) {
        startSpin(p.bank, p.emitter, frame, p.requestFrame);
    } else {
        emitterState.scatter.active = true;
        emitterState.scatter.spawned = 0;
        ++emitterState.scatter.generation;
        ++activeScatters;
        push(Pending{.frame = frame,
                     .kind = PendingKind::ScatterSpawn,
                     .bank = p.bank,
                     .emitter = p.emitter,
                     .requestFrame = p.requestFrame,
                     .generation = emitterState.scatter.generation});
    }
    runtime.lastAcceptFrame = frame;
    emitterState.lastAcceptFrame = frame;
    if (rate.maxTriggers > 0) runtime.acceptFrames.push_back(frame);
}

void BankPlayer::Impl::handleRelease(const Pending& p) {
    BankRuntime& runtime = banks[size_t(p.bank)];
    const BankDesc& desc = *runtime.desc;
    auto found = runtime.emitters.find(p.emitter);
    if (found == runtime.emitters.end()) {
        ++runtime.stats.ignored;
        return;
    }
    BankEmitterState& state = found->second;
    if (desc.kind == BankKind::Scatter) {
        if (!state.scatter.active) {
            ++runtime.stats.ignored;
            return;
        }
        state.scatter.active = false;
        --activeScatters;
        return;
    }
    if (desc.kind != BankKind::MultiPart || !state.spin.active) {
        ++runtime.stats.ignored;
        return;
    }
    Spin& spin = state.spin;
    // The loop's next wrap at or after the release: the loop stops on the frame its cycle ends and the
    // stop part starts on that frame.
    int64_t wrap = spin.loopStartFrame;
    if (p.frame > spin.loopStartFrame) {
        const int64_t cycles = (p.frame - spin.loopStartFrame + spin.periodFrames - 1) / spin.periodFrames;
        wrap = spin.loopStartFrame + cycles * spin.periodFrames;
    }
    output->stop(spin.loop, Fade{}, wrap);
    ActiveVoice* voice = nullptr;
    for (auto& v : voices)
        if (v.order == spin.voiceOrder) voice = &v;
    if (desc.parts.stop.handle.valid()) {
        PlayParams params = spin.params;
        params.loop = LoopMode::Once;
        params.startFrame = wrap;
        spin.stop = output->play(desc.parts.stop.handle, params);
        log(BankPlay{.bank = p.bank,
                     .emitter = p.emitter,
                     .part = BankPart::Stop,
                     .requestFrame = p.requestFrame,
                     .startFrame = wrap,
                     .endFrame = wrap + spin.stopFrames,
                     .pitchSemitones = params.pitchSemitones,
                     .gainDb = params.gainDb,
                     .pan = params.pan,
                     .voice = spin.stop});
        if (voice && voice->voiceCount < 3) {
            voice->voiceStartFrames[voice->voiceCount] = wrap;
            voice->voices[voice->voiceCount++] = spin.stop;
        }
    }
    for (auto& play : plays)
        if (play.voice == spin.loop && play.part == BankPart::Loop) play.endFrame = wrap;
    if (voice) voice->endFrame = wrap + (desc.parts.stop.handle.valid() ? spin.stopFrames : 0);
    spin.active = false;
    --activeSpins;
}

void BankPlayer::Impl::handleSpawn(const Pending& p) {
    BankRuntime& runtime = banks[size_t(p.bank)];
    const ScatterDesc& scatter = runtime.desc->scatter;
    BankEmitterState& state = runtime.emitters[p.emitter];
    if (!state.scatter.active || state.scatter.generation != p.generation) return;
    if (random.nextUnit() < scatter.density) {
        if (makeRoom(p.bank, p.frame))
            playOneShot(p.bank, p.emitter, p.frame, p.requestFrame);
        else
            ++runtime.stats.rejected;
        ++state.scatter.spawned;
    }
    if (scatter.count > 0 && state.scatter.spawned >= scatter.count) {
        state.scatter.active = false;
        --activeScatters;
        return;
    }
    const int64_t span = std::max<int64_t>(0, scatter.maxIntervalFrames - scatter.minIntervalFrames);
    const int64_t interval = std::max<int64_t>(
        1, scatter.minIntervalFrames + std::min(span, int64_t(random.nextUnit() * double(span + 1))));
    push(Pending{.frame = p.frame + interval,
                 .kind = PendingKind::ScatterSpawn,
                 .bank = p.bank,
                 .emitter = p.emitter,
                 .requestFrame = p.frame + interval,
                 .generation = p.generation});
}

// ---- voices --------------------------------------------------------------------------------------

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

SelectionStream& BankPlayer::Impl::streamFor(int bank, uint32_t emitter) {
    BankRuntime& runtime = banks[size_t(bank)];
    if (runtime.desc->memory == BankMemory::Global) return *runtime.stream;
    auto& state = runtime.emitters[emitter];
    if (!state.stream) state.stream = std::make_unique<SelectionStream>(*runtime.desc);
    return *state.stream;
}

void BankPlayer::Impl::notePick(BankRuntime& runtime, SelectionStream& stream, int index, bool counted) {
    ++stream.picks;
    if (stream.previous == index) ++runtime.stats.immediateRepeats;
    const int64_t last = stream.lastPickNumber[size_t(index)];
    if (last >= 0) {
        const int64_t gap = stream.picks - last;
        if (runtime.stats.minGap < 0 || gap < runtime.stats.minGap) runtime.stats.minGap = gap;
    }
    stream.lastPickNumber[size_t(index)] = stream.picks;
    stream.previous = index;
    if (stream.selector.config().mode == SelectionMode::Shuffle) {
        // The selector refills (adds a full set) when the picked variation had no copy left.
        if (stream.bag[size_t(index)] <= 0)
            for (size_t i = 0; i < stream.bag.size(); ++i)
                stream.bag[i] += stream.copies[i];
        --stream.bag[size_t(index)];
    }
    stream.recent.push_back(index);
    while (stream.recent.size() > stream.recentCapacity)
        stream.recent.pop_front();
    if (counted) {
        ++runtime.stats.picks;
        ++runtime.stats.playsPerVariation[size_t(index)];
    }
}

void BankPlayer::Impl::rebuildRestored(SelectionStream& stream, int64_t frame) {
    // Restored memory: draw from a full bag the copies that the saved bag lacks, and the sequence's last
    // pick (each the only eligible item, from a generator that is not the player's), then set the history
    // to the saved picks.
    stream.restorePending = false;
    SeededRandom scratch(0);
    std::vector<uint8_t>& only = scratchFlags;
    only.assign(size_t(stream.selector.size()), 0);
    bool drew = false;
    auto drawOnly = [&](int index) {
        only[size_t(index)] = 1;
        stream.selector.pick(scratch, frame, &only);
        only[size_t(index)] = 0;
        drew = true;
    };
    const SelectionMode mode = stream.selector.config().mode;
    if (mode == SelectionMode::Shuffle) {
        for (size_t i = 0; i < stream.copies.size(); ++i)
            for (int n = stream.copies[i] - std::clamp(stream.bag[i], 0, stream.copies[i]); n > 0; --n)
                drawOnly(int(i));
        for (size_t i = 0; i < stream.copies.size(); ++i)
            stream.bag[i] = std::clamp(stream.bag[i], 0, stream.copies[i]);
    } else if (mode == SelectionMode::Sequence && !stream.recent.empty()) {
        drawOnly(stream.recent.back());
    }
    stream.history.clear();
    for (int index : stream.recent)
        stream.history.push(uint32_t(index));
    stream.lastPickFrame = drew ? frame : -1;
}

int BankPlayer::Impl::pick(SelectionStream& stream, int64_t frame) {
    if (stream.restorePending) rebuildRestored(stream, frame);
    // A pick after the reset timeout starts afresh: the selector refills its bag and restarts its
    // sequence; the history is the stream's, cleared here.
    const int64_t timeout = stream.selector.config().resetTimeoutFrames;
    if (timeout >= 0 && stream.lastPickFrame >= 0 && frame - stream.lastPickFrame > timeout) {
        stream.history.clear();
        stream.bag = stream.copies;
    }
    stream.lastPickFrame = frame;
    return stream.selector.pick(random, frame);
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

// ---- keys ----------------------------------------------------------------------------------------

int keyTonicPitchClass(const std::string& key) noexcept {
    // [spaces] letter [# | b] [spaces mode] [spaces], nothing else.
    size_t i = 0;
    const auto spaces = [&] {
        while (i < key.size() && key[i] == ' ')
            ++i;
    };
    spaces();
    if (i >= key.size()) return -1;
    static const int kLetters[7] = {9, 11, 0, 2, 4, 5, 7}; // A B C D E F G
    const char letter = char(key[i] >= 'a' && key[i] <= 'z' ? key[i] - 32 : key[i]);
    if (letter < 'A' || letter > 'G') return -1;
    int pc = kLetters[letter - 'A'];
    ++i;
    if (i < key.size() && key[i] == '#')
        ++pc, ++i;
    else if (i < key.size() && key[i] == 'b')
        --pc, ++i;
    const size_t beforeMode = i;
    spaces();
    if (i < key.size()) {
        if (i == beforeMode) return -1; // "Cx", "Cmajor": the mode is a separate word
        std::string mode;
        while (i < key.size() && key[i] != ' ')
            mode.push_back(char(key[i] >= 'A' && key[i] <= 'Z' ? key[i] + 32 : key[i])), ++i;
        if (mode != "major" && mode != "minor" && mode != "maj" && mode != "min" && mode != "m") return -1;
        spaces();
        if (i < key.size()) return -1;
    }
    return (pc % 12 + 12) % 12;
}

int transposeToKeySemitones(int rootNote, const std::string& key) noexcept {
    const int tonic = keyTonicPitchClass(key);
    if (tonic < 0 || rootNote < 0) return 0;
    return smallestInterval(rootNote, tonic); // -6..+5, as acid loops move
}

// ---- clocks --------------------------------------------------------------------------------------

FixedBankClock::FixedBankClock(const BankClockDesc& desc, int sampleRate)
    : m_clock(TempoMap::constant(desc.tempoBpm), MeterMap::simple(desc.beatsPerBar, desc.beatUnit),
              sampleRate, desc.anchorFrame, 0.0),
      m_gridBeats(desc.gridBeats), m_key(desc.key) {}

} // namespace segue::music
