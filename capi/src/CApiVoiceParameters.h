#pragma once
// The C API's side of voice parameters ("scope": "voice", docs/parameters.md#voice-parameters): which
// loaded scene a voice's sound belongs to, so that segue_voice_play starts the voice where its
// parameters' defaults put it and the scene's timeline tracks it until it ends.
//
// Threads: [control].
#include "CApiEngine.h"

#include <string>

namespace segue::capi {

struct VoiceParameterOwner {
    LoadedScene* scene = nullptr; // null: no loaded scene has voice parameters for the sound
    std::string sound;            // the scene's id of the sound
};

// [control] The scene whose voice parameters drive voices of `sound`.
VoiceParameterOwner voiceParameterOwner(segue_engine& engine, SoundHandle sound);
// [control] Tracks `voice`, started with `play` (engine frames, as the game passed them).
void trackVoiceParameters(segue_engine& engine, const VoiceParameterOwner& owner, VoiceHandle voice,
                          const PlayParams& play);

} // namespace segue::capi
