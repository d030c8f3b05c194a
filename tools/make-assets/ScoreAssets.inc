// Included by tools/make-assets/main.cpp inside its anonymous namespace: the stems, bridges and stingers
// of the demo interactive score (content/score.json), `segue-make-assets --score OUTDIR`.
//
// Everything is 22050 Hz mono FLAC at 120 bpm in A minor (one beat = 11025 frames). Loop stems are
// exactly 2 bars (88200 frames) and seamless: notes are rendered with wrap-around modulo the loop, so a
// note that rings past the end continues at the start, and frame 88200 would equal frame 0. Bridges and
// stingers carry a one-beat pickup before their entry marker (and the stingers' is half a beat for
// "discover"), and a tail after their exit.

constexpr int kScoreRate = 22050;
constexpr int64_t kScoreBeat = 11025; // 120 bpm

double midiHz(double midi) { return 440.0 * std::pow(2.0, (midi - 69.0) / 12.0); }

enum class ScoreVoice { Pad, Pluck, Bass, Bell, Lead, Kick, Snare, Hat };

struct ScoreNote {
    double beat;
    double lengthBeats;
    double midi;
    double gain;
    ScoreVoice voice;
};

// Adds one note into `out`; with loopFrames > 0 frames wrap around (seamless loops).
void addScoreNote(std::vector<float>& out, int64_t loopFrames, const ScoreNote& n, uint64_t seed) {
    const int rate = kScoreRate;
    const double hz = midiHz(n.midi);
    const int64_t start = int64_t(std::llround(n.beat * kScoreBeat));
    const int64_t held = int64_t(std::llround(n.lengthBeats * kScoreBeat));
    double attackS = 0.005, decayS = 0.4, releaseS = 0.05;
    switch (n.voice) {
    case ScoreVoice::Pad: attackS = 0.35, decayS = 1e9, releaseS = 0.5; break;
    case ScoreVoice::Pluck: decayS = 0.35; break;
    case ScoreVoice::Bass: decayS = 0.5; break;
    case ScoreVoice::Bell: decayS = 0.9, releaseS = 0.6; break;
    case ScoreVoice::Lead: attackS = 0.02, decayS = 1.5; break;
    case ScoreVoice::Kick: decayS = 0.18; break;
    case ScoreVoice::Snare: decayS = 0.12; break;
    case ScoreVoice::Hat: decayS = 0.03; break;
    }
    const int64_t total = held + int64_t(releaseS * rate);
    NoiseSource noise(seed);
    StateVariableFilter filter;
    if (n.voice == ScoreVoice::Snare) filter.setCutoff(1800.0, 0.8, rate);
    if (n.voice == ScoreVoice::Hat) filter.setCutoff(7000.0, 0.7, rate);
    for (int64_t i = 0; i < total; ++i) {
        const double t = double(i) / rate;
        double env = std::min(1.0, t / attackS) * std::exp(-t / decayS);
        if (i >= held) env *= 0.5 + 0.5 * std::cos(kPi * double(i - held) / double(total - held));
        double x = 0.0;
        switch (n.voice) {
        case ScoreVoice::Pad:
            for (int h = 1; h <= 4; ++h) x += sinCycles(hz * h * t) / (h * h);
            x += 0.5 * sinCycles(hz * 1.003 * t);
            break;
        case ScoreVoice::Pluck:
            for (int h = 1; h <= 6; ++h) x += sinCycles(hz * h * t) * std::exp(-t * h * 3.0) / h;
            break;
        case ScoreVoice::Bass:
            for (int h = 1; h <= 8; ++h) x += sinCycles(hz * h * t) * std::exp(-t * h * 2.0) / h;
            break;
        case ScoreVoice::Bell:
            x = sinCycles(hz * t) + 0.5 * sinCycles(hz * 2.76 * t) * std::exp(-t * 3) + 0.25 * sinCycles(hz * 5.4 * t) * std::exp(-t * 6);
            break;
        case ScoreVoice::Lead:
            for (int h = 1; h <= 9; h += 2) x += sinCycles(hz * h * t) / h;
            break;
        case ScoreVoice::Kick: {
            // Phase of the sweep, integrated in closed form.
            x = sinCycles(50.0 * t + 110.0 * (1.0 - std::exp(-t * 30.0)) / 30.0) * 1.4;
            break;
        }
        case ScoreVoice::Snare: x = filter.process(noise.nextBipolar()).bandpass * 2.5 + 0.5 * sinCycles(185.0 * t) * std::exp(-t * 25); break;
        case ScoreVoice::Hat: x = filter.process(noise.nextBipolar()).highpass * 0.8; break;
        }
        int64_t frame = start + i;
        if (loopFrames > 0) frame %= loopFrames;
        if (frame < 0 || frame >= int64_t(out.size())) continue;
        out[size_t(frame)] += float(n.gain * env * x);
    }
}

Asset scoreAsset(const std::string& name, int64_t frames, int64_t loopFrames, const std::vector<ScoreNote>& notes,
                 uint64_t seed, double peakDbfs = -3.0) {
    Asset asset{.fileName = name, .format = segue::FileFormat::Flac, .sampleRate = kScoreRate, .channels = 1, .ditherSeed = seed};
    asset.samples.assign(size_t(frames), 0.0f);
    uint64_t noteSeed = seed * 7919;
    for (const ScoreNote& n : notes) addScoreNote(asset.samples, loopFrames, n, ++noteSeed);
    normalizePeak(asset.samples, peakDbfs);
    return asset;
}

// Two bars of 8 beats; `pattern` gives midi notes per step of `stepBeats`.
std::vector<ScoreNote> scoreLine(const std::vector<double>& midi, double stepBeats, double lengthBeats, double gain, ScoreVoice voice,
                                 double offsetBeats = 0.0) {
    std::vector<ScoreNote> notes;
    for (size_t i = 0; i < midi.size(); ++i)
        if (midi[i] > 0) notes.push_back({offsetBeats + double(i) * stepBeats, lengthBeats, midi[i], gain, voice});
    return notes;
}

std::vector<ScoreNote> scoreDrums(const std::string& kick, const std::string& snare, const std::string& hat) {
    // One character per sixteenth over two bars (32 steps): 'x' hit, 'o' soft hit, '.' rest.
    std::vector<ScoreNote> notes;
    auto add = [&](const std::string& steps, ScoreVoice voice, double gain) {
        for (size_t i = 0; i < steps.size(); ++i)
            if (steps[i] != '.') notes.push_back({double(i) * 0.25, 0.2, 60, steps[i] == 'x' ? gain : gain * 0.4, voice});
    };
    add(kick, ScoreVoice::Kick, 1.0);
    add(snare, ScoreVoice::Snare, 0.8);
    add(hat, ScoreVoice::Hat, 0.5);
    return notes;
}

std::vector<ScoreNote> concatNotes(std::vector<ScoreNote> a, const std::vector<ScoreNote>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

std::vector<Asset> makeScoreAssets() {
    const int64_t loop = 8 * kScoreBeat; // 2 bars
    std::vector<Asset> assets;
    // explore: pads and arpeggios
    assets.push_back(scoreAsset("explore-pad-1.flac", loop, loop,
                                {{0, 8, 45, 0.3, ScoreVoice::Pad}, {0, 8, 52, 0.25, ScoreVoice::Pad}, {0, 8, 55, 0.2, ScoreVoice::Pad},
                                 {0, 8, 59, 0.2, ScoreVoice::Pad}, {0, 8, 60, 0.2, ScoreVoice::Pad}}, 301));
    assets.push_back(scoreAsset("explore-pad-2.flac", loop, loop,
                                {{0, 4, 41, 0.3, ScoreVoice::Pad}, {0, 4, 48, 0.25, ScoreVoice::Pad}, {0, 4, 52, 0.2, ScoreVoice::Pad},
                                 {0, 4, 57, 0.2, ScoreVoice::Pad}, {4, 4, 43, 0.3, ScoreVoice::Pad}, {4, 4, 50, 0.25, ScoreVoice::Pad},
                                 {4, 4, 52, 0.2, ScoreVoice::Pad}, {4, 4, 59, 0.2, ScoreVoice::Pad}}, 302));
    assets.push_back(scoreAsset("explore-arp-1.flac", loop, loop,
                                scoreLine({57, 60, 64, 67, 71, 67, 64, 60, 57, 60, 64, 67, 72, 71, 67, 64}, 0.5, 0.45, 0.5, ScoreVoice::Pluck), 303));
    assets.push_back(scoreAsset("explore-arp-2.flac", loop, loop,
                                scoreLine({65, 69, 72, 76, 0, 72, 69, 0, 67, 71, 74, 79, 0, 74, 71, 0}, 0.5, 0.45, 0.5, ScoreVoice::Pluck), 304));
    // tension: a pulsing low line over a tritone drone, and ticks
    assets.push_back(scoreAsset("tension-pulse-1.flac", loop, loop,
                                concatNotes(scoreLine({33, 33, 33, 33, 33, 33, 34, 33, 33, 33, 33, 33, 33, 33, 36, 34}, 0.5, 0.3, 0.7, ScoreVoice::Bass),
                                            {{0, 8, 45, 0.15, ScoreVoice::Pad}, {0, 8, 51, 0.12, ScoreVoice::Pad}}), 305));
    assets.push_back(scoreAsset("tension-pulse-2.flac", loop, loop,
                                concatNotes(scoreLine({29, 29, 29, 29, 29, 29, 30, 29, 28, 28, 28, 28, 28, 28, 31, 28}, 0.5, 0.3, 0.7, ScoreVoice::Bass),
                                            {{0, 8, 41, 0.15, ScoreVoice::Pad}, {0, 8, 47, 0.12, ScoreVoice::Pad}}), 306));
    assets.push_back(scoreAsset("tension-ticks-1.flac", loop, loop, scoreDrums("................................", "................................", "x..o.ox..o.ox..ox..o.ox..o.ox..o"), 307, -9.0));
    assets.push_back(scoreAsset("tension-ticks-2.flac", loop, loop,
                                scoreLine({0, 81, 0, 81, 0, 84, 0, 81, 0, 81, 0, 79, 0, 81, 0, 76}, 0.5, 0.2, 0.3, ScoreVoice::Bell), 308, -9.0));
    // battle: drums, and bass + lead
    assets.push_back(scoreAsset("battle-drums-1.flac", loop, loop,
                                scoreDrums("x...x...x...x.x.x...x...x..xx...", "....x.......x.......x.......x.o.", "x.x.x.x.x.x.x.x.x.x.x.x.x.x.x.xx"), 309));
    assets.push_back(scoreAsset("battle-drums-2.flac", loop, loop,
                                scoreDrums("x..x..x...x.x...x..x..x...x.xx..", "....x..o....x.......x..o....x.xx", "xoxoxoxoxoxoxoxoxoxoxoxoxoxoxoxo"), 310));
    assets.push_back(scoreAsset("battle-lead-1.flac", loop, loop,
                                concatNotes(scoreLine({33, 33, 45, 33, 33, 43, 33, 45, 29, 29, 41, 29, 31, 31, 43, 31}, 0.5, 0.4, 0.6, ScoreVoice::Bass),
                                            scoreLine({69, 0, 72, 76, 0, 74, 72, 0, 65, 0, 69, 72, 67, 0, 71, 74}, 0.5, 0.45, 0.25, ScoreVoice::Lead)), 311));
    assets.push_back(scoreAsset("battle-lead-2.flac", loop, loop,
                                concatNotes(scoreLine({29, 29, 41, 29, 31, 31, 43, 31, 33, 33, 45, 33, 33, 33, 40, 43}, 0.5, 0.4, 0.6, ScoreVoice::Bass),
                                            scoreLine({77, 76, 74, 72, 74, 0, 71, 0, 72, 74, 76, 0, 76, 79, 81, 0}, 0.5, 0.45, 0.25, ScoreVoice::Lead)), 312));
    // bridges: a 1-beat pickup, one bar, a 1-beat tail (beat 0 of the file is the pickup)
    const int64_t bridgeFrames = 6 * kScoreBeat;
    std::vector<ScoreNote> rise;
    for (int i = 0; i < 20; ++i) rise.push_back({i * 0.25, 0.2, 60, 0.25 + 0.04 * i, ScoreVoice::Snare});
    rise = concatNotes(rise, scoreLine({45, 47, 48, 50, 52, 53, 55, 56, 57}, 0.5, 0.45, 0.5, ScoreVoice::Pluck, 1.0));
    rise.push_back({5, 0.2, 60, 1.0, ScoreVoice::Kick});
    assets.push_back(scoreAsset("bridge-rise.flac", bridgeFrames, 0, rise, 313));
    assets.push_back(scoreAsset("bridge-fall.flac", bridgeFrames, 0,
                                concatNotes(scoreLine({0, 81, 79, 76, 74, 72, 71, 69, 0, 0}, 0.5, 0.8, 0.4, ScoreVoice::Bell),
                                            {{1, 4, 45, 0.2, ScoreVoice::Pad}, {1, 4, 52, 0.15, ScoreVoice::Pad}}), 314));
    // stingers: "hit" swells for a beat into an A minor hit; "discover" is a grace note into a bell arpeggio
    std::vector<ScoreNote> hit;
    for (int i = 0; i < 8; ++i) hit.push_back({i * 0.125, 0.1, 60, 0.1 + 0.08 * i, ScoreVoice::Hat});
    hit = concatNotes(hit, {{1, 0.2, 60, 1.0, ScoreVoice::Kick}, {1, 2, 33, 0.7, ScoreVoice::Bass}, {1, 2, 69, 0.3, ScoreVoice::Lead},
                            {1, 2, 72, 0.3, ScoreVoice::Lead}, {1, 2, 76, 0.3, ScoreVoice::Lead}});
    assets.push_back(scoreAsset("sting-hit.flac", 4 * kScoreBeat, 0, hit, 315));
    assets.push_back(scoreAsset("sting-discover.flac", int64_t(2.5 * kScoreBeat), 0,
                                {{0, 0.4, 88, 0.3, ScoreVoice::Bell}, {0.5, 1, 81, 0.5, ScoreVoice::Bell}, {0.75, 1, 84, 0.5, ScoreVoice::Bell},
                                 {1.0, 1, 88, 0.5, ScoreVoice::Bell}}, 316, -6.0));
    return assets;
}
