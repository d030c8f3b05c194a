// The "ducking" section (docs/parameters.md#ducking-and-sidechain). Each rule:
//   {"target": "music", "source": "dialogue", "trigger": "voices", "depth_db": -12,
//    "attack_ms": 40, "hold_ms": 150, "release_ms": 600}
//   {"target": "music", "source": "sfx", "trigger": "level", "threshold_db": -30, "depth_db": -6}
// and the order check shared with the inserts' "sidechain" keys.
#include "scene/SceneDucking.h"

#include "segue/core/scene/SceneReference.h"

#include <algorithm>
#include <cmath>

namespace segue::scene {

namespace {

const std::vector<std::string> kRuleKeys{"target",       "source",    "trigger", "depth_db",
                                         "threshold_db", "attack_ms", "hold_ms", "release_ms"};
const std::vector<std::string> kTriggers{"voices", "level"};
constexpr double kMaxTimeMs = 60000.0;

// The buses and the edges that order them: parent and sends (routing), then each accepted order edge.
class OrderGraph {
public:
    explicit OrderGraph(const SceneDesc& desc) {
        for (const SceneBus& b : desc.buses)
            m_ids.push_back(b.id);
        if (std::find(m_ids.begin(), m_ids.end(), "master") == m_ids.end()) m_ids.push_back("master");
        m_edges.resize(m_ids.size());
        for (const SceneBus& b : desc.buses) {
            if (!b.parent.empty()) add(indexOf(b.id), indexOf(b.parent));
            for (const SceneSend& s : b.sends)
                add(indexOf(b.id), indexOf(s.to));
        }
    }
    const std::vector<std::string>& ids() const { return m_ids; }
    int indexOf(const std::string& id) const {
        const auto it = std::find(m_ids.begin(), m_ids.end(), id);
        return it == m_ids.end() ? -1 : int(it - m_ids.begin());
    }
    void add(int from, int to) {
        if (from >= 0 && to >= 0) m_edges[size_t(from)].push_back(to);
    }
    // A path from `from` to `to` ("a -> b -> c"), or empty.
    std::string path(int from, int to) const {
        std::vector<int> previous(m_ids.size(), -2), stack{from};
        previous[size_t(from)] = -1;
        while (!stack.empty()) {
            const int b = stack.back();
            stack.pop_back();
            if (b == to) {
                std::string text = m_ids[size_t(to)];
                for (int at = previous[size_t(to)]; at >= 0; at = previous[size_t(at)])
                    text = m_ids[size_t(at)] + " -> " + text;
                return text;
            }
            for (const int next : m_edges[size_t(b)])
                if (previous[size_t(next)] == -2) {
                    previous[size_t(next)] = b;
                    stack.push_back(next);
                }
        }
        return {};
    }

private:
    std::vector<std::string> m_ids;
    std::vector<std::vector<int>> m_edges;
};

// Checks the order edge source -> user ("a rule's source before its target"); `pointer` names the source.
void addOrderEdge(const SceneContext& context, OrderGraph& graph, const std::string& source,
                  const std::string& user, const std::string& pointer, const std::string& what) {
    const int from = graph.indexOf(source), to = graph.indexOf(user);
    if (from < 0)
        failUnknownName(context, pointer, "the id of a bus in /buses or \"master\"", source, graph.ids());
    if (from == to)
        context.expected(pointer, "another bus than '" + user + "' (" + what + " cannot be its own source)",
                         foundName(source));
    const std::string cycle = graph.path(to, from);
    if (!cycle.empty())
        context.expected(pointer,
                         "a bus that '" + user + "' does not feed (" + what +
                             " needs its source processed first)",
                         foundName(source) + ", fed by it: " + cycle);
    graph.add(from, to);
}

SceneDuckRule parseRule(const SceneContext& context, const Json& value, const std::string& pointer,
                        const OrderGraph& graph, int sampleRate) {
    const ObjectView view(context, value, pointer, kRuleKeys, "a ducking rule");
    SceneDuckRule rule;
    rule.pointer = pointer;
    rule.target = view.requiredString("target", "the id of the bus to duck");
    if (graph.indexOf(rule.target) < 0)
        failUnknownName(context, view.child("target"), "the id of a bus in /buses or \"master\"", rule.target,
                        graph.ids());
    rule.source = view.requiredString("source", "the id of the bus whose activity ducks the target");
    rule.trigger = view.choice("trigger", 0, kTriggers) == 0 ? DuckTrigger::Voices : DuckTrigger::Level;
    rule.depthDb = view.number("depth_db", -12.0, -96.0, 0.0, "dB");
    if (rule.trigger == DuckTrigger::Level) {
        if (!view.has("threshold_db"))
            context.expected(view.child("threshold_db"),
                             "a threshold in dB (required with \"trigger\": \"level\")", "nothing");
        rule.thresholdDb = view.number("threshold_db", -40.0, -120.0, 0.0, "dB");
    } else if (const Json* threshold = view.find("threshold_db")) {
        context.expected(view.child("threshold_db"),
                         "no 'threshold_db' with \"trigger\": \"voices\" (only a level trigger has one)",
                         describeJson(*threshold));
    }
    const auto frames = [&](const char* key, double fallbackMs) {
        const double ms = view.number(key, fallbackMs, 0.0, kMaxTimeMs, "ms");
        return int64_t(std::llround(ms * double(sampleRate) / 1000.0));
    };
    rule.attackFrames = frames("attack_ms", 10.0);
    rule.holdFrames = frames("hold_ms", 0.0);
    rule.releaseFrames = frames("release_ms", 250.0);
    return rule;
}

} // namespace

void parseDucking(const SceneContext& context, const Json* list, SceneDesc& desc, int sampleRate) {
    OrderGraph graph(desc);
    for (const SceneBus& bus : desc.buses)
        for (const SceneInsert& insert : bus.inserts)
            if (!insert.sidechain.empty())
                addOrderEdge(context, graph, insert.sidechain, bus.id, insert.sidechainPointer,
                             "a sidechain");
    if (!list) return;
    if (!list->is_array()) context.expected("/ducking", "a list of ducking rules", describeJson(*list));
    for (size_t i = 0; i < list->size(); ++i) {
        const std::string pointer = "/ducking/" + std::to_string(i);
        SceneDuckRule rule = parseRule(context, (*list)[i], pointer, graph, sampleRate);
        addOrderEdge(context, graph, rule.source, rule.target, pointer + "/source", "a ducking rule");
        desc.ducking.push_back(std::move(rule));
    }
}

} // namespace segue::scene
