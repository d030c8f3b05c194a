// BankPlayer's state file: the repetition memory of every selection stream, as versioned JSON.
//
//   {"segue_bank_state": 1,
//    "banks": [{"id": "coin", "variations": ["coin-1", "coin-2", "coin-3"],
//               "global": [2, 0, 1],                 (BankMemory::Global: the recent picks, oldest first)
//               "emitters": {"reel1": [1, 0]},       (BankMemory::PerEmitter)
//               "global_bag": [1, 0, 1],             (shuffle banks: copies left in the bag, per variation)
//               "emitter_bags": {"reel1": [0, 1, 1]}}]}
//
// A bank whose variation list changed since the save is skipped (its memory no longer means anything);
// a bank the file does not name keeps its memory.
#include "banks/BankPlayerImpl.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace segue::music {

namespace {

constexpr int kBankStateVersion = 1;

using Json = nlohmann::json;

Json bagOf(const SelectionStream& stream) {
    Json list = Json::array();
    for (int n : stream.bag)
        list.push_back(n);
    return list;
}

Json recentOf(const SelectionStream& stream) {
    Json list = Json::array();
    // Restored picks entered `recent` when they were read, so a save right after a restore is the same.
    for (int index : stream.recent)
        list.push_back(index);
    return list;
}

} // namespace

std::string BankPlayer::saveStateText() const {
    const Impl& m = *m_impl;
    Json banks = Json::array();
    for (const BankRuntime& runtime : m.banks) {
        const BankDesc& desc = *runtime.desc;
        if (desc.variations.empty()) continue;
        Json bank = {{"id", desc.id}};
        Json names = Json::array();
        for (const auto& v : desc.variations)
            names.push_back(v.sound.id);
        bank["variations"] = names;
        const bool shuffle = desc.selection == SelectionMode::Shuffle;
        if (runtime.stream) {
            bank["global"] = recentOf(*runtime.stream);
            if (shuffle) bank["global_bag"] = bagOf(*runtime.stream);
        }
        Json emitters = Json::object(), bags = Json::object();
        for (const auto& [id, state] : runtime.emitters)
            if (state.stream) {
                emitters[m.emitterNames[id]] = recentOf(*state.stream);
                if (shuffle) bags[m.emitterNames[id]] = bagOf(*state.stream);
            }
        if (!emitters.empty()) bank["emitters"] = emitters;
        if (!bags.empty()) bank["emitter_bags"] = bags;
        banks.push_back(bank);
    }
    // Emitter names come from the game: bytes that are not UTF-8 are saved as U+FFFD instead of throwing.
    return Json{{"segue_bank_state", kBankStateVersion}, {"banks", banks}}.dump(
               1, ' ', false, Json::error_handler_t::replace) +
           "\n";
}

namespace {

// One selection stream's saved memory, checked against the bank set; applied only when all are valid.
struct Restore {
    int bank;
    std::string emitter;
    bool global;
    std::vector<int> picks;
    std::vector<int> bag; // empty = not saved
};

// Reads a state file's "banks" and checks every entry (nothing is applied here).
class RestoreReader {
public:
    RestoreReader(const BankSet& set, const std::string& name) : m_set(set), m_name(name) {}

    Error fail(const std::string& pointer, const std::string& what) const {
        return makeError(ErrorCode::CorruptFile, m_name + ": " + pointer + ": expected " + what);
    }

    Result<std::vector<Restore>> read(const Json& banks) const {
        std::vector<Restore> restores;
        for (size_t b = 0; b < banks.size(); ++b)
            if (auto ok = readBank(banks[b], "/banks/" + std::to_string(b), restores); !ok) return ok.error();
        return restores;
    }

private:
    Result<void> readPicks(const Json& list, const std::string& pointer, size_t variations,
                           std::vector<int>& out) const {
        if (!list.is_array()) return fail(pointer, "an array of variation indices");
        for (size_t i = 0; i < list.size(); ++i) {
            const Json& v = list[i];
            if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() >= int64_t(variations))
                return fail(pointer + "/" + std::to_string(i),
                            "a variation index 0.." + std::to_string(int64_t(variations) - 1));
            out.push_back(v.get<int>());
        }
        return {};
    }

    Result<void> readBag(const Json& list, const std::string& pointer, const BankDesc& desc,
                         std::vector<int>& out) const {
        if (!list.is_array() || list.size() != desc.variations.size())
            return fail(pointer, "an array of " + std::to_string(desc.variations.size()) + " copy counts");
        for (size_t i = 0; i < list.size(); ++i) {
            if (!list[i].is_number_integer() || list[i].get<int64_t>() < 0 ||
                list[i].get<int64_t>() > 1000000)
                return fail(pointer + "/" + std::to_string(i), "a copy count 0..1000000");
            out.push_back(list[i].get<int>());
        }
        return {};
    }

    Result<void> readBank(const Json& entry, const std::string& at, std::vector<Restore>& restores) const {
        if (!entry.is_object() || !entry.contains("id") || !entry["id"].is_string())
            return fail(at, "a bank with an id");
        const int bank = m_set.findBank(entry["id"].get<std::string>());
        if (bank < 0) return {}; // a bank that no longer exists
        const BankDesc& desc = m_set.banks[size_t(bank)];
        const auto names = entry.find("variations");
        if (names == entry.end() || !names->is_array())
            return fail(at + "/variations", "an array of sound ids");
        bool same = names->size() == desc.variations.size();
        for (size_t i = 0; same && i < names->size(); ++i)
            same = (*names)[i].is_string() && (*names)[i].get<std::string>() == desc.variations[i].sound.id;
        if (!same) return {}; // the content changed: its memory no longer applies
        if (const auto global = entry.find("global"); global != entry.end()) {
            Restore r{bank, "", true, {}};
            if (auto ok = readPicks(*global, at + "/global", desc.variations.size(), r.picks); !ok) return ok;
            if (const auto bag = entry.find("global_bag"); bag != entry.end())
                if (auto ok = readBag(*bag, at + "/global_bag", desc, r.bag); !ok) return ok;
            if (desc.memory == BankMemory::Global) restores.push_back(std::move(r));
        }
        if (const auto emitters = entry.find("emitters"); emitters != entry.end()) {
            if (!emitters->is_object()) return fail(at + "/emitters", "an object of emitter -> picks");
            for (const auto& [emitterName, list] : emitters->items()) {
                Restore r{bank, emitterName, false, {}};
                if (auto ok =
                        readPicks(list, at + "/emitters/" + emitterName, desc.variations.size(), r.picks);
                    !ok)
                    return ok;
                if (const auto bags = entry.find("emitter_bags"); bags != entry.end()) {
                    if (!bags->is_object())
                        return fail(at + "/emitter_bags", "an object of emitter -> copy counts");
                    if (const auto bag = bags->find(emitterName); bag != bags->end())
                        if (auto ok = readBag(*bag, at + "/emitter_bags/" + emitterName, desc, r.bag); !ok)
                            return ok;
                }
                if (desc.memory == BankMemory::PerEmitter) restores.push_back(std::move(r));
            }
        }
        return {};
    }

    const BankSet& m_set;
    const std::string& m_name;
};

} // namespace

Result<void> BankPlayer::restoreStateText(const std::string& text, const std::string& name) {
    Impl& m = *m_impl;
    Json root;
    try {
        root = Json::parse(text);
    } catch (const Json::exception& e) { // parse_error, or out_of_range for a number beyond double
        return makeError(ErrorCode::CorruptFile, name + ": malformed JSON: " + e.what());
    }
    const RestoreReader reader(*m.set, name);
    if (!root.is_object()) return reader.fail("(root)", "a bank state object");
    const auto version = root.find("segue_bank_state");
    if (version == root.end() || !version->is_number_integer() ||
        version->get<int64_t>() != kBankStateVersion)
        return reader.fail("/segue_bank_state", "bank state format version 1");
    const auto banks = root.find("banks");
    if (banks == root.end() || !banks->is_array()) return reader.fail("/banks", "an array of banks");

    // Check everything first, then apply: nothing changes on error.
    Result<std::vector<Restore>> restores = reader.read(*banks);
    if (!restores) return std::move(restores).error();
    for (Restore& r : *restores) {
        BankRuntime& runtime = m.banks[size_t(r.bank)];
        std::unique_ptr<SelectionStream>* slot = &runtime.stream;
        if (!r.global) slot = &runtime.emitters[emitter(r.emitter)].stream;
        *slot = std::make_unique<SelectionStream>(*runtime.desc);
        SelectionStream& stream = **slot;
        // The history and the measures continue from the saved picks.
        for (int index : r.picks)
            m.notePick(runtime, stream, index, false);
        if (!r.bag.empty()) stream.bag = std::move(r.bag); // else as the saved picks left a full bag
        stream.restorePending = true;
    }
    return {};
}

Result<void> BankPlayer::saveState(const std::string& path) const {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out)
        return makeError(ErrorCode::WriteFailed, path + ": cannot open the bank state file for writing");
    out << saveStateText();
    out.close();
    if (!out) return makeError(ErrorCode::WriteFailed, path + ": cannot write the bank state file");
    return {};
}

Result<void> BankPlayer::loadState(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(ErrorCode::FileNotFound, path + ": no bank state file");
    std::ostringstream text;
    text << in.rdbuf();
    return restoreStateText(text.str(), path);
}

} // namespace segue::music
