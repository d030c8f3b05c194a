// org.segue.drive: a tube-amp style drive, a transformer (an effect played by MIDI).
//
// Signal: input gain (drive_db, plus velocity_to_drive_db x the velocity of the last note-on), a tone
// tilt around 800 Hz before the shaper, an asymmetric soft clipper tanh(x + bias) - tanh(bias) (the bias
// adds even harmonics, as a tube stage does), a 10 Hz DC blocker, output gain, and a dry/wet mix.
// MIDI: CC 1 -> drive_db, CC 74 -> tone, CC 91 -> mix (declared with segue.midi-mappings/1, so the host
// turns them into parameter changes); note-on velocity drives harder. Every gain is smoothed over 10 ms.
#include "common/Builtin.h"

#include <algorithm>
#include <array>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;
using sdk::MidiMessage;

enum : uint32_t { kDriveDb, kTone, kBias, kMix, kOutputDb, kVelocityToDriveDb };

const char* const kFeatures[] = {SEGUE_FEATURE_DISTORTION, SEGUE_FEATURE_STEREO, nullptr};

class DrivePlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;
    static constexpr int kChannels = 2;
    static constexpr double kToneSplitHz = 800.0;
    static constexpr double kDcBlockHz = 10.0;

    explicit DrivePlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::numberParam(kDriveDb, "drive_db", "dB", 0.0, 48.0, 12.0));
        addParam(sdk::numberParam(kTone, "tone", "", -1.0, 1.0, 0.0));
        addParam(sdk::numberParam(kBias, "bias", "", 0.0, 0.5, 0.1));
        addParam(sdk::numberParam(kMix, "mix", "", 0.0, 1.0, 1.0));
        addParam(sdk::numberParam(kOutputDb, "output_db", "dB", -48.0, 12.0, -6.0));
        addParam(sdk::numberParam(kVelocityToDriveDb, "velocity_to_drive_db", "dB", 0.0, 24.0, 12.0));
        addMidiMapping(-1, 1, kDriveDb);
        addMidiMapping(-1, 74, kTone);
        addMidiMapping(-1, 91, kMix);
        setAudioPorts(kChannels, kChannels, true);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        for (auto* s : {&m_driveDb, &m_tone, &m_bias, &m_mix, &m_outputDb}) s->setLength(sampleRate, 0.010);
        m_toneCoefficient = 1.0 - std::exp(-2.0 * std::numbers::pi * kToneSplitHz / sampleRate);
        m_dcCoefficient = std::exp(-2.0 * std::numbers::pi * kDcBlockHz / sampleRate);
        return true;
    }
    void reset() noexcept override {
        m_lowState = {};
        m_dcIn = {};
        m_dcOut = {};
        m_velocityDb = 0.0;
        m_driveDb.setTarget(param(kDriveDb));
        for (auto* s : {&m_driveDb, &m_tone, &m_bias, &m_mix, &m_outputDb}) s->snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        switch (id) {
        case kDriveDb: m_driveDb.setTarget(value + m_velocityDb); break;
        case kTone: m_tone.setTarget(value); break;
        case kBias: m_bias.setTarget(value); break;
        case kMix: m_mix.setTarget(value); break;
        case kOutputDb: m_outputDb.setTarget(value); break;
        default: break;
        }
    }
    void midi(const MidiMessage& m, uint32_t) noexcept override {
        if (m.kind != MidiMessage::Kind::NoteOn) return;
        m_velocityDb = param(kVelocityToDriveDb) * (double(m.data2) / 127.0);
        m_driveDb.setTarget(param(kDriveDb) + m_velocityDb);
    }
    uint32_t tailFrames() const noexcept override {
        // The DC blocker's decay (time constant 1 / (2 pi 10 Hz)): 12 time constants = -104 dB.
        return uint32_t(std::ceil(12.0 / (2.0 * std::numbers::pi * kDcBlockHz) * sampleRate()));
    }

    void render(const AudioBlock& block) override {
        for (uint32_t i = 0; i < block.frames; ++i) {
            const double drive = dbToGain(m_driveDb.next());
            const double tone = m_tone.next();
            const double bias = m_bias.next();
            const double mix = m_mix.next();
            const double output = dbToGain(m_outputDb.next());
            const double offset = std::tanh(bias);
            const double lowGain = 1.0 - 0.75 * tone, highGain = 1.0 + 0.75 * tone;
            for (int c = 0; c < kChannels; ++c) {
                const double x = block.in(uint32_t(c))[i];
                m_lowState[size_t(c)] = dsp::flushTiny(m_lowState[size_t(c)] + m_toneCoefficient * (x - m_lowState[size_t(c)]));
                const double low = m_lowState[size_t(c)];
                const double tilted = lowGain * low + highGain * (x - low);
                const double shaped = std::tanh(drive * tilted + bias) - offset;
                // DC blocker: y = x - x1 + R y1
                const double y = dsp::flushTiny(shaped - m_dcIn[size_t(c)] + m_dcCoefficient * m_dcOut[size_t(c)]);
                m_dcIn[size_t(c)] = shaped;
                m_dcOut[size_t(c)] = y;
                block.out(uint32_t(c))[i] = float((1.0 - mix) * x + mix * output * y);
            }
        }
    }

    sdk::LinearSmoother m_driveDb, m_tone, m_bias, m_mix, m_outputDb;
    double m_toneCoefficient = 0.1, m_dcCoefficient = 0.999;
    double m_velocityDb = 0.0;
    std::array<double, kChannels> m_lowState{}, m_dcIn{}, m_dcOut{};
};

const segue_plugin_descriptor DrivePlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT, "org.segue.drive", "Segue Drive", kVendor, kVersion,
    "Tube-amp style drive whose drive, tone and mix follow MIDI CC and note velocity", SEGUE_PLUGIN_TRANSFORMER,
    kFeatures};

} // namespace

const segue_plugin_factory* driveFactory() { return sdk::factoryOf<DrivePlugin>(); }

} // namespace segue::builtin
