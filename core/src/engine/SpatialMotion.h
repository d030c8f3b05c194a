#pragma once
// MotionTrack: the path of an emitter or a listener over engine frames, audio thread only (one per voice
// slot and per listener, preallocated; SpatialMotion.cpp).
//
// The path is a chain of straight pieces, each a start frame, the position there and a velocity (and, for
// emitters, the direction the cone points). An update at frame F (Engine::setVoiceEmitter, setListener)
// replaces what was planned from F on with a straight move from where the path was at F to where the
// update's own motion puts it one update interval later (the frames since the previous update, at most
// kMaxBlendSeconds), then the update's motion itself. So the path never jumps: a game that passes its
// velocities gets the motion it describes exactly, one that passes only positions gets straight lines
// between them, one update late.
//
// The last kPieces pieces are kept: the emission time of a sound heard now may lie in the past (the
// propagation delay, up to kMaxDelaySeconds), and is found on the piece that was in effect then
// (`emission`). An emission older than the oldest kept piece extends that piece backwards.

#include "segue/core/spatial/Vec3.h"

#include <array>
#include <cstdint>

namespace segue::detail {

struct MotionPiece {
    int64_t startFrame = 0;
    spatial::Vec3 position{};  // metres, at startFrame
    spatial::Vec3 velocity{};  // metres per second
    spatial::Vec3 direction{}; // unit, or zero (omnidirectional)
};

// Where the sound heard at a frame left its emitter.
struct Emission {
    double delaySeconds = 0.0; // the heard frame minus the emission time
    spatial::Vec3 position{};  // the emitter's position at the emission time
    spatial::Vec3 direction{}; // its direction then
};

class MotionTrack {
public:
    static constexpr int kPieces = 16;
    static constexpr double kMaxBlendSeconds = 0.25;
    static constexpr double kMaxDelaySeconds = 30.0; // a longer delay is held there

    // [audio] Starts the path at `frame` with one piece.
    void reset(int64_t frame, const spatial::Vec3& position, const spatial::Vec3& velocity,
               const spatial::Vec3& direction) noexcept;
    // [audio] An update at `frame`, not before the previous update's frame (commands apply in frame order).
    void update(int64_t frame, const spatial::Vec3& position, const spatial::Vec3& velocity,
                const spatial::Vec3& direction, double sampleRate) noexcept;
    // [any] The piece in effect at `frame` (the oldest kept one for frames before it).
    const MotionPiece& pieceAt(int64_t frame) const noexcept;
    spatial::Vec3 positionAt(int64_t frame, double sampleRate) const noexcept;
    // [any] The emission of the sound heard at `frame` by a listener at `listener` when sound travels at
    // `speed` (metres per second: the speed of sound over the doppler factor): the latest time te <= frame
    // with (frame - te) speed = |listener - x(te)|. On a piece the root is closed form (a quadratic); where
    // the path turns between pieces the earliest emission after the turn whose sound has already arrived
    // is the turn itself.
    Emission emission(int64_t frame, const spatial::Vec3& listener, double speed,
                      double sampleRate) const noexcept;
    int pieces() const noexcept { return m_count; }

private:
    // i = 0 is the newest piece.
    const MotionPiece& newer(int i) const noexcept {
        return m_pieces[size_t((m_newest - i + kPieces) % kPieces)];
    }
    void push(const MotionPiece& piece) noexcept;

    std::array<MotionPiece, kPieces> m_pieces{};
    int m_newest = 0;
    int m_count = 0;
    int64_t m_lastUpdateFrame = 0;     // the frame of the last update (or of the start)
    int64_t m_previousUpdateFrame = 0; // the frame of the update before it: the blend runs that long
};

} // namespace segue::detail
