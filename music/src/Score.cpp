// Score: look-ups by id and name (the score itself is built by ScoreParser.cpp).
//
// Threads: [any] (a Score is immutable once parsed).
#include "segue/music/Score.h"

namespace segue::music {

int Score::findCue(const std::string& id) const {
    for (size_t i = 0; i < cues.size(); ++i)
        if (cues[i].id == id) return int(i);
    return -1;
}

int Score::findStinger(const std::string& id) const {
    for (size_t i = 0; i < stingers.size(); ++i)
        if (stingers[i].id == id) return int(i);
    return -1;
}

int Score::findCategory(const std::string& name) const {
    for (const auto& entry : categories)
        if (entry.first == name) return entry.second;
    return -1;
}

} // namespace segue::music
