// BankPlayer: the bank properties a game parameter drives (BankProperty): changes scheduled by frame and
// applied, frame-exact, before the trigger decisions of their frame.
#include "banks/BankPlayerImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>

namespace segue::music {

namespace {
struct PropertyName {
    BankProperty property;
    const char* name;
    double low, high;
};
constexpr PropertyName kProperties[] = {
    {BankProperty::PitchRangeSemitones, "pitch_range_semitones", 0.0, 24.0},
    {BankProperty::GainRangeDb, "gain_range_db", 0.0, 72.0},
    {BankProperty::BaseGainDb, "base_gain_db", -144.0, 24.0},
    {BankProperty::RateLimitMax, "rate_limit_max", 1.0, 100000.0},
};
const PropertyName& entry(BankProperty property) {
    for (const PropertyName& p : kProperties)
        if (p.property == property) return p;
    return kProperties[0];
}
UniformRange around(const UniformRange& own, double halfWidth) {
    const double centre = 0.5 * (own.minValue + own.maxValue);
    return UniformRange{centre - halfWidth, centre + halfWidth};
}
} // namespace

const char* toString(BankProperty property) noexcept {
    return entry(property).name;
}

bool parseBankProperty(const std::string& name, BankProperty& out) noexcept {
    for (const PropertyName& p : kProperties)
        if (name == p.name) {
            out = p.property;
            return true;
        }
    return false;
}

void bankPropertyRange(BankProperty property, double& low, double& high) noexcept {
    low = entry(property).low;
    high = entry(property).high;
}

void BankPlayer::setBankProperty(int bank, BankProperty property, double value, int64_t atFrame) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    if (bank < 0 || bank >= int(m.banks.size())) return;
    const PropertyName& p = entry(property);
    const PropertyChange change{std::max(atFrame, m.now), bank, property,
                                std::clamp(std::isnan(value) ? p.low : value, p.low, p.high)};
    const auto at = std::upper_bound(m.propertyChanges.begin(), m.propertyChanges.end(), change.frame,
                                     [](int64_t frame, const PropertyChange& c) { return frame < c.frame; });
    m.propertyChanges.insert(at, change);
}

double BankPlayer::bankProperty(int bank, BankProperty property) const {
    const BankDesc& d = *m_impl->banks.at(size_t(bank)).desc;
    switch (property) {
    case BankProperty::PitchRangeSemitones:
        return 0.5 * (d.pitchSemitones.maxValue - d.pitchSemitones.minValue);
    case BankProperty::GainRangeDb:
        return 0.5 * (d.gainDb.maxValue - d.gainDb.minValue);
    case BankProperty::BaseGainDb:
        return d.baseGainDb;
    case BankProperty::RateLimitMax:
        return double(d.rateLimit.maxTriggers);
    }
    return 0.0;
}

void BankPlayer::Impl::applyPropertyChanges(int64_t throughFrame) {
    size_t applied = 0;
    for (; applied < propertyChanges.size() && propertyChanges[applied].frame <= throughFrame; ++applied) {
        const PropertyChange& c = propertyChanges[applied];
        BankRuntime& runtime = banks[size_t(c.bank)];
        if (!runtime.driven) {
            runtime.driven = std::make_unique<BankDesc>(*runtime.desc);
            runtime.desc = runtime.driven.get();
        }
        BankDesc& d = *runtime.driven;
        const BankDesc& own = set->banks[size_t(c.bank)];
        switch (c.property) {
        case BankProperty::PitchRangeSemitones:
            d.pitchSemitones = around(own.pitchSemitones, c.value);
            break;
        case BankProperty::GainRangeDb:
            d.gainDb = around(own.gainDb, c.value);
            break;
        case BankProperty::BaseGainDb:
            d.baseGainDb = c.value;
            break;
        case BankProperty::RateLimitMax:
            if (own.rateLimit.maxTriggers > 0)
                d.rateLimit.maxTriggers = std::max(1, int(std::lround(c.value)));
            break;
        }
    }
    propertyChanges.erase(propertyChanges.begin(), propertyChanges.begin() + long(applied));
}

} // namespace segue::music
