#pragma once
// The banks' part of scene files: the "banks" section (docs/banks.md).
//
//   registerBankSceneExtension()  registers the "banks" section with the core scene parser; the
//                                 extension it creates builds a BankPlayer over the scene's Engine and
//                                 sends the section's own trigger list before each block. Module code in
//                                 a static library is only linked when referenced: the CLI and the tests
//                                 call this.
//   parseBanks                    the section into a BankSet, all or nothing, with sounds and buses
//                                 resolved in an applied scene (checkBanks: the same checks on the
//                                 SceneDesc alone, run by parseScene); messages read
//                                 "<scene file>: /banks/banks/3/avoid_last: expected ..., found ...".
//   findBankPlayer                the player of an applied scene, for game code (trigger, release,
//                                 setClock to follow the music engine, saveState).
//
// Threads: [control].

#include "segue/core/Scene.h"
#include "segue/music/banks/BankPlayer.h"

#include <memory>

namespace segue::music {

void registerBankSceneExtension(SceneRegistry& registry); // into a registry the caller owns
void registerBankSceneExtension();                        // into SceneRegistry::global(), once

// `engine` gives the sounds' lengths (soundInfo); `instance` the scene's sounds and buses by id.
Result<BankSet> parseBanks(const SceneDesc& scene, const SceneInstance& instance, const Engine& engine);
// The same checks against the scene's own sound and bus ids, nothing loaded: parseScene runs it (the
// section check registerBankSceneExtension registers), so a scene with a bad banks section never loads.
Result<void> checkBanks(const SceneDesc& scene);

// The bank player of an applied scene (null when the scene has no "banks" section).
BankPlayer* findBankPlayer(const SceneInstance& instance);

} // namespace segue::music
