// Event scripts: a JSON timeline of game actions ({"segue_music_script": 1, "events": [...]}), parsed with
// the scene layer's JSON walker; the actions themselves are read by the score parser (ScoreParser.cpp).
//
// Threads: [control].
#include "EventScript.h"
#include "segue/music/MusicScene.h"

#include <exception>
#include <fstream>
#include <sstream>

namespace segue::music {

Result<std::vector<ScriptAction>> parseEventScript(const std::string& text, const std::string& path,
                                                   const Score& score, int sampleRate,
                                                   double* durationSeconds) {
    const scene::SceneContext context(path);
    scene::Json root;
    try {
        root = scene::Json::parse(text);
    } catch (const scene::Json::exception& e) { // parse_error, or out_of_range for a number beyond double
        return makeError(ErrorCode::SceneSyntax, path + ": malformed JSON: " + e.what());
    }
    try {
        const scene::ObjectView v(context, root, "", {"segue_music_script", "duration_s", "events"},
                                  "an event script");
        const scene::Json* version = v.find("segue_music_script");
        if (!version || !version->is_number_integer() || version->get<int64_t>() != kMusicScriptVersion)
            context.expected("/segue_music_script", "music script format version 1",
                             version ? scene::describeJson(*version) : "nothing");
        const double duration = v.number("duration_s", 0.0, 0.0, 1e7, "seconds");
        if (durationSeconds) *durationSeconds = duration;
        const scene::Json* events = v.array("events", "script actions");
        if (!events) return std::vector<ScriptAction>{};
        return parseScriptActions(context, *events, "/events", score, sampleRate);
    } catch (const scene::SceneFailure& failure) {
        return failure.error;
    } catch (const std::exception& e) { // a type error would be a bug of this parser: reported, never thrown
        return makeError(ErrorCode::Internal, path + ": event script parser: " + e.what());
    }
}

Result<std::vector<ScriptAction>> loadEventScript(const std::string& path, const Score& score, int sampleRate,
                                                  double* durationSeconds) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(ErrorCode::FileNotFound, path + ": cannot open the event script");
    std::stringstream text;
    text << in.rdbuf();
    return parseEventScript(text.str(), path, score, sampleRate, durationSeconds);
}

} // namespace segue::music
