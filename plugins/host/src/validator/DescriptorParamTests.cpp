// Validator tests "descriptor", "params" and "param-fuzz": what the plug-in says of itself and of
// its parameters, and parameter changes at random.
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

void testDescriptor(Context& c) {
    Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(c.path);
    if (!library) fail(library.error().message);
    const segue_plugin_factory* f = (*library)->factory();
    const uint32_t count = f->get_plugin_count(f);
    std::vector<std::string> ids;
    for (uint32_t i = 0; i < count; ++i) {
        const segue_plugin_descriptor* d = f->get_plugin_descriptor(f, i);
        if (!d) fail("descriptor " + std::to_string(i) + " of " + std::to_string(count) + " is NULL");
        if (!d->id) fail("descriptor " + std::to_string(i) + " has no id");
        if (std::find(ids.begin(), ids.end(), d->id) != ids.end())
            fail(std::string("id '") + d->id + "' appears twice");
        ids.emplace_back(d->id);
    }
    const segue_plugin_descriptor* d = nullptr;
    for (uint32_t i = 0; i < count; ++i)
        if (c.id == f->get_plugin_descriptor(f, i)->id) d = f->get_plugin_descriptor(f, i);
    if (!d) fail("no descriptor with id '" + c.id + "'");
    if (!segue_version_is_compatible(d->abi))
        fail("descriptor ABI version " + std::to_string(d->abi.major) + "." + std::to_string(d->abi.minor));
    const std::string id = d->id;
    bool charsOk = !id.empty() && id.front() != '.' && id.back() != '.' &&
                   id.find('.') != std::string::npos && id.find("..") == std::string::npos;
    for (char ch : id)
        charsOk = charsOk && (std::isalnum((unsigned char)ch) || ch == '.' || ch == '-' || ch == '_');
    // LV2 plug-ins hosted through segue-lv2.so keep their URI: "lv2:<URI>" (no space or control character).
    if (id.rfind(lv2::kIdPrefix, 0) == 0)
        charsOk = id.size() > 4 &&
                  std::none_of(id.begin(), id.end(), [](char ch) { return (unsigned char)ch <= ' '; });
    if (!charsOk)
        fail("id '" + id + "' is not reverse-domain ([A-Za-z0-9._-], at least one dot, no empty part)");
    for (const char* field : {d->name, d->vendor, d->version})
        if (!field || !*field) fail("name, vendor and version must be non-empty strings");
    if (!d->description) fail("description is NULL (use \"\")");
    if (d->kind != SEGUE_PLUGIN_INSTRUMENT && d->kind != SEGUE_PLUGIN_EFFECT &&
        d->kind != SEGUE_PLUGIN_TRANSFORMER)
        fail("kind " + std::to_string(int(d->kind)) + " is none of instrument, effect, transformer");
    if (!d->features) fail("features is NULL (use an empty list)");
    for (const char* const* ft = d->features; *ft; ++ft)
        if (!**ft || std::strchr(*ft, ' '))
            fail(std::string("feature '") + *ft + "' is empty or has a space");
    Harness h(c.path, c.id);
    if (h.plugin()->desc != d) fail("plugin->desc is not the factory's descriptor");
    const PluginInstance& in = h.instance();
    if (d->kind == SEGUE_PLUGIN_INSTRUMENT && in.inputChannels() != 0)
        fail("an instrument declares " + std::to_string(in.inputChannels()) + " input channels (expected 0)");
    if (d->kind != SEGUE_PLUGIN_INSTRUMENT && in.inputChannels() == 0)
        fail("an effect declares no input channel");
    if (in.outputChannels() < 1) fail("no output channel");
}

void testParams(Context& c) {
    Harness h(c.path, c.id);
    PluginInstance& in = h.instance();
    const segue_plugin_params* ext = in.paramsExtension();
    if (!ext) {
        c.note = "no parameters";
        return;
    }
    if (!ext->count || !ext->get_info || !ext->get_value || !ext->value_to_text || !ext->text_to_value ||
        !ext->flush)
        fail("segue.params/1 has a NULL function");
    segue_param_info info{};
    if (ext->get_info(h.plugin(), ext->count(h.plugin()), &info)) fail("get_info(count) returned true");
    std::vector<uint32_t> ids;
    std::vector<std::string> names;
    for (const ParamDesc& p : in.params()) {
        const std::string where = "parameter " + std::to_string(p.id) + " '" + p.name + "'";
        if (p.name.empty()) fail("parameter " + std::to_string(p.id) + " has no name");
        if (std::find(ids.begin(), ids.end(), p.id) != ids.end()) fail(where + ": id used twice");
        if (std::find(names.begin(), names.end(), p.name) != names.end()) fail(where + ": name used twice");
        ids.push_back(p.id);
        names.push_back(p.name);
        if (!std::isfinite(p.minValue) || !std::isfinite(p.maxValue) || !std::isfinite(p.defaultValue))
            fail(where + ": non-finite range or default");
        if (!(p.minValue < p.maxValue))
            fail(where + ": min " + fmt(p.minValue) + " is not below max " + fmt(p.maxValue));
        if (p.defaultValue < p.minValue || p.defaultValue > p.maxValue)
            fail(where + ": default outside the range");
        if (p.stepped() && (p.minValue != std::floor(p.minValue) || p.maxValue != std::floor(p.maxValue) ||
                            p.defaultValue != std::floor(p.defaultValue)))
            fail(where + ": stepped, but its range or default is not whole");
        if ((p.flags & SEGUE_PARAM_BYPASS) && (p.minValue != 0.0 || p.maxValue != 1.0))
            fail(where + ": bypass must range 0..1");
        Result<double> value = in.paramValue(p.id);
        if (!value || *value != p.defaultValue) fail(where + ": get_value after create is not the default");
        // value -> text -> value at a spread of values
        std::vector<double> probes{p.minValue, p.maxValue, p.defaultValue};
        std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
        for (int i = 0; i < 5 + 2 * c.strictness; ++i)
            probes.push_back(p.stepped() ? std::round(u(c.random)) : u(c.random));
        std::vector<std::string> enumNames;
        for (double v : probes) {
            const std::string text = in.valueToText(p.id, v);
            if (text.empty()) fail(where + ": value_to_text(" + fmt(v) + ") gave nothing");
            Result<double> back = in.textToValue(p.id, text);
            if (!back) fail(where + ": text_to_value('" + text + "') failed");
            const double tolerance =
                p.stepped() ? 0.0 : 1e-3 * (std::fabs(v) + (p.maxValue - p.minValue) * 1e-3);
            if (!(std::fabs(*back - v) <= tolerance))
                fail(where + ": " + fmt(v, 9) + " -> '" + text + "' -> " + fmt(*back, 9));
        }
        if (p.isEnum()) {
            for (double v = p.minValue; v <= p.maxValue; v += 1.0) {
                const std::string name = in.valueToText(p.id, v);
                if (std::find(enumNames.begin(), enumNames.end(), name) != enumNames.end())
                    fail(where + ": enum value name '" + name + "' used twice");
                enumNames.push_back(name);
            }
        }
    }
    char small[1];
    if (!in.params().empty() &&
        ext->value_to_text(h.plugin(), in.params()[0].id, in.params()[0].defaultValue, small, 0))
        fail("value_to_text into a buffer of 0 bytes returned true");
    c.note = std::to_string(in.params().size()) + " parameters";
}

void testParamFuzz(Context& c) {
    Harness h(c.path, c.id);
    std::vector<ParamDesc> params;
    for (const ParamDesc& p : h.instance().params())
        if (p.flags & SEGUE_PARAM_AUTOMATABLE) params.push_back(p);
    if (params.empty()) {
        c.note = "no automatable parameter";
        return;
    }
    h.activate(48000.0, 2048);
    std::uniform_int_distribution<size_t> pick(0, params.size() - 1);
    std::uniform_real_distribution<double> unit(-0.1, 1.1);
    OutputCheck check;
    const int blocks = 10 + 10 * c.strictness;
    for (int b = 0; b < blocks; ++b) {
        const uint32_t frames = randomBlock(c.random, 2048);
        fillInput(h, Signal::Noise, frames, c.random);
        EventList events;
        for (uint32_t f = 0; f < frames; ++f) { // a change on every frame, values beyond the range included
            const ParamDesc& p = params[pick(c.random)];
            events.param(f, p.id, p.minValue + unit(c.random) * (p.maxValue - p.minValue));
        }
        if (h.instrument()) {
            EventList notes;
            randomNotes(notes, frames, c.random, 4);
            events.events.insert(events.events.end(), notes.events.begin(), notes.events.end());
            events.sort();
        }
        h.process(frames, events, false);
        for (auto& o : h.out())
            check.add(o.data(), frames);
    }
    check.require("parameters changed on every frame",
                  1e4f); // +80 dBFS: extreme settings may be loud, not unbounded
    c.note = std::to_string(params.size()) + " parameters";
}
} // namespace segue::plugins::validator
