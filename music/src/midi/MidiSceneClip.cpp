// MIDI clips written in scene files (see MidiSceneClip.h).
#include "midi/MidiSceneClip.h"

#include <cmath>
#include <cstdio>

namespace segue::music::midi {

namespace {

using scene::Json;
using scene::ObjectView;
using scene::SceneContext;

// The position of a clip item in the cue's beats.
double positionOf(const SceneContext& context, const ObjectView& v, const MeterMap& meter,
                  double pickupBeats) {
    if (v.has("beat") == v.has("at"))
        context.expected(v.pointer(), "exactly one of 'beat' or 'at'", v.has("at") ? "both" : "neither");
    double beat = 0.0;
    if (v.has("beat")) {
        beat = v.number("beat", 0.0, -pickupBeats, 1e6, "beats");
    } else {
        const Json& text = *v.find("at");
        const std::string what = "a position \"bar:beat\" (1-based; bar 0 is the pickup bar; e.g. \"2:3.5\")";
        if (!text.is_string()) context.expected(v.child("at"), what, scene::describeJson(text));
        long long bar = 0;
        double inBar = 0.0;
        char tail = 0;
        if (std::sscanf(text.get<std::string>().c_str(), "%lld:%lf%c", &bar, &inBar, &tail) != 2 || bar < 0 ||
            bar > 100000 || !(inBar >= 1.0) || inBar > 65.0)
            context.expected(v.child("at"), what, scene::describeJson(text));
        beat = meter.beatOfBar(bar - 1) + (inBar - 1.0);
        if (beat < -pickupBeats - 1e-9)
            context.expected(v.child("at"),
                             "a position inside the pickup (" + std::to_string(pickupBeats) +
                                 " beats) or after it",
                             scene::describeJson(text) + " (beat " + std::to_string(beat) + ")");
    }
    return beat;
}

uint8_t channelOf(const ObjectView& v) {
    return uint8_t(v.integer("channel", 1, 1, 16) - 1);
}

} // namespace

std::shared_ptr<const MidiClip> parseInlineClip(const SceneContext& context, const Json& value,
                                                const std::string& pointer, const MeterMap& meter,
                                                double pickupBeats) {
    const ObjectView view(context, value, pointer, {"notes", "cc", "bend", "end_beat"},
                          "a MIDI clip (object) or a .mid file (string)");
    auto clip = std::make_shared<MidiClip>();
    size_t items = 0;
    if (const Json* notes = view.array("notes", "notes")) {
        for (size_t i = 0; i < notes->size(); ++i) {
            const std::string p = view.child("notes") + "/" + std::to_string(i);
            const ObjectView n(context, (*notes)[i], p,
                               {"beat", "at", "note", "length_beats", "velocity", "channel"}, "a note");
            const double beat = positionOf(context, n, meter, pickupBeats);
            if (!n.has("note"))
                context.expected(n.child("note"), "a MIDI note number 0..127 (required key 'note')",
                                 "nothing");
            const uint8_t note = uint8_t(n.integer("note", 60, 0, 127));
            const double length = n.number("length_beats", 1.0, 1.0 / 1024.0, 1e5, "beats");
            const uint8_t velocity = uint8_t(n.integer("velocity", 100, 1, 127));
            const uint8_t channel = channelOf(n);
            clip->events.push_back({beat, {uint8_t(0x90 | channel), note, velocity}});
            clip->events.push_back({beat + length, {uint8_t(0x80 | channel), note, 0}});
            ++items;
        }
    }
    if (const Json* ccs = view.array("cc", "controller changes")) {
        for (size_t i = 0; i < ccs->size(); ++i) {
            const std::string p = view.child("cc") + "/" + std::to_string(i);
            const ObjectView c(context, (*ccs)[i], p, {"beat", "at", "cc", "value", "channel"},
                               "a controller change");
            const double beat = positionOf(context, c, meter, pickupBeats);
            if (!c.has("cc"))
                context.expected(c.child("cc"), "a controller number 0..119 (required key 'cc')", "nothing");
            if (!c.has("value"))
                context.expected(c.child("value"), "a controller value 0..127 (required key 'value')",
                                 "nothing");
            const uint8_t number = uint8_t(c.integer("cc", 0, 0, 119));
            const uint8_t data = uint8_t(c.integer("value", 0, 0, 127));
            clip->events.push_back({beat, {uint8_t(0xB0 | channelOf(c)), number, data}});
            ++items;
        }
    }
    if (const Json* bends = view.array("bend", "pitch bends")) {
        for (size_t i = 0; i < bends->size(); ++i) {
            const std::string p = view.child("bend") + "/" + std::to_string(i);
            const ObjectView b(context, (*bends)[i], p, {"beat", "at", "value", "channel"}, "a pitch bend");
            const double beat = positionOf(context, b, meter, pickupBeats);
            if (!b.has("value"))
                context.expected(b.child("value"), "a pitch bend -8192..8191 (required key 'value')",
                                 "nothing");
            const int raw = int(b.integer("value", 0, -8192, 8191)) + 8192;
            clip->events.push_back(
                {beat, {uint8_t(0xE0 | channelOf(b)), uint8_t(raw & 0x7F), uint8_t(raw >> 7)}});
            ++items;
        }
    }
    if (items == 0) context.expected(pointer, "a clip with at least one note, cc or bend", "none");
    clip->endBeat = view.number("end_beat", -1e9, -pickupBeats, 1e6, "beats");
    clip->finish();
    return clip;
}

} // namespace segue::music::midi
