#pragma once
// The one page `segue monitor` serves: HTML with inline CSS and JavaScript that polls /state.json five
// times a second (MonitorState.h) and draws bus meters, voices, the music's state, a scrolling timeline
// of the last 20 s of music events, and plug-in faults. No external resources: it works offline.
//
// What tests read in its DOM: #cue and #category (the music as heard), #barbeat, #polls (state
// documents received), and per bus a .meter element with data-bus, data-peak (linear, latest) and
// data-max-peak (the largest seen since the page loaded).
//
// Threads: [any] (a constant).

namespace segue::cli {

extern const char* const kMonitorPage;

} // namespace segue::cli
