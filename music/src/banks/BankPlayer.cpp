// BankPlayer: the game API (triggers, releases, dispatch, queries), keys and fixed clocks. The rest of
// the player lives in rooms of its own: BankTriggers.cpp (the two stages of a trigger: quantise, then
// cooldowns and rate limits), BankVoices.cpp (voice limits, stealing, one-shots and spins),
// BankSelection.cpp (selection streams and their picks), BankState.cpp (the state file).
#include "banks/BankPlayerImpl.h"
#include "segue/music/loops/LoopMetadata.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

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
        m.applyPropertyChanges(p.frame); // the values a game parameter set for this frame
        m.handle(p);
    }
    m.applyPropertyChanges(untilFrame - 1);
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
