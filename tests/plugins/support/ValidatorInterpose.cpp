// The `segue` program's interposer of malloc and the pthread locks
// (tools/segue/commands/PluginInterpose.cpp), compiled into segue_plugins_tests too, so that the validator's
// `realtime` test really counts the allocations and locks of plug-ins inside process() when the tests run it.
// It counts only on a thread whose segue::plugins::rt::t_watching is set (around process() in the validator's
// children); every other call goes straight to glibc.
#include "../../../tools/segue/commands/PluginInterpose.cpp"
