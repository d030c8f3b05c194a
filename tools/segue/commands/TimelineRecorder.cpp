// TimelineRecorder.h: the render timeline's data from the event stream.
#include "TimelineRecorder.h"

#include "segue/music/MusicEngine.h"
#include "segue/music/MusicScene.h"
#include "segue/music/Score.h"

#include <functional>

namespace segue::cli {

TimelineRecorder::TimelineRecorder(const LoadedScene& scene, std::string title) : m_scene(scene) {
    m_data.title = std::move(title);
    m_data.sampleRate = scene.desc.sampleRate;
    const music::MusicEngine* engine = music::findMusicEngine(scene.instance);
    if (!engine) return;
    // A cue's category: the category whose root container holds it (at any depth); the first one wins.
    const music::Score& score = engine->score();
    for (const auto& [category, root] : score.categories) {
        const int index = int(m_data.categories.size());
        m_data.categories.push_back(category);
        std::vector<bool> seen(score.containers.size(), false);
        std::function<void(int)> walk = [&](int container) {
            if (container < 0 || size_t(container) >= score.containers.size() || seen[size_t(container)])
                return;
            seen[size_t(container)] = true;
            for (const music::ContainerChild& child : score.containers[size_t(container)].children) {
                if (child.isContainer)
                    walk(child.index);
                else if (child.index >= 0 && size_t(child.index) < score.cues.size())
                    m_cueCategory.emplace(score.cues[size_t(child.index)].id, index);
            }
        };
        walk(root);
    }
}

int TimelineRecorder::categoryOf(const std::string& cue) const {
    const auto it = m_cueCategory.find(cue);
    return it == m_cueCategory.end() ? -1 : it->second;
}

void TimelineRecorder::musicEvent(const music::MusicEvent& e) {
    using T = music::MusicEventType;
    switch (e.type) {
    case T::Beat:
    case T::Bar:
        m_data.beats.push_back({e.frame, e.bar, e.type == T::Bar ? 1 : e.beat});
        break;
    case T::CueStart:
        m_data.cues.push_back({e.cue, categoryOf(e.cue), e.frame, -1});
        break;
    case T::CueEnd:
        for (auto it = m_data.cues.rbegin(); it != m_data.cues.rend(); ++it)
            if (it->cue == e.cue && it->endFrame < 0) {
                it->endFrame = e.frame;
                break;
            }
        break;
    case T::Stopped:
        for (TimelineCue& c : m_data.cues)
            if (c.endFrame < 0) c.endFrame = e.frame;
        break;
    case T::TransitionScheduled:
        m_data.transitions.push_back({e.from, e.cue, categoryOf(e.cue), e.requestFrame, e.frame, false});
        break;
    case T::TransitionPerformed:
        for (TimelineTransition& t : m_data.transitions)
            if (!t.performed && t.to == e.cue && t.frame == e.frame) {
                t.performed = true;
                break;
            }
        break;
    case T::StingerScheduled:
        m_data.stingers.push_back({e.cue, e.requestFrame, e.frame, true, ""});
        break;
    case T::StingerRejected:
        m_data.stingers.push_back({e.cue, e.requestFrame, e.requestFrame, false, e.name});
        break;
    default:
        break;
    }
}

void TimelineRecorder::sample() {
    // What the block just rendered saw, from its first frame.
    const int64_t frame = m_blockStart;
    m_blockStart = m_scene.engine->renderedFrames();
    const double voices = m_scene.engine->stats().activeVoices;
    if (m_data.voices.empty() || m_data.voices.back().value != voices)
        m_data.voices.push_back({frame, voices});
    if (const music::MusicEngine* engine = music::findMusicEngine(m_scene.instance)) {
        const double intensity = engine->intensityAt(frame);
        if (m_data.intensity.empty() || m_data.intensity.back().value != intensity)
            m_data.intensity.push_back({frame, intensity});
    }
}

TimelineData TimelineRecorder::finish(const DecodedAudio& audio) {
    TimelineData data = m_data;
    measureTimelineAudio(data, audio);
    return data;
}

} // namespace segue::cli
