// MotionTrack (SpatialMotion.h): straight pieces of an emitter's or listener's path, and the emission
// time of a sound on them. [audio] for the edits, [any] for the queries; no allocation.
#include "SpatialMotion.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segue::detail {

using spatial::Vec3;

void MotionTrack::reset(int64_t frame, const Vec3& position, const Vec3& velocity,
                        const Vec3& direction) noexcept {
    m_count = 0;
    m_newest = 0;
    m_lastUpdateFrame = m_previousUpdateFrame = frame;
    push(MotionPiece{frame, position, velocity, direction});
}

void MotionTrack::push(const MotionPiece& piece) noexcept {
    if (m_count > 0) m_newest = (m_newest + 1) % kPieces;
    m_pieces[size_t(m_newest)] = piece;
    m_count = std::min(m_count + 1, kPieces);
}

void MotionTrack::update(int64_t frame, const Vec3& position, const Vec3& velocity, const Vec3& direction,
                         double sampleRate) noexcept {
    // What was planned from `frame` on (the end of an earlier blend, an update at the same frame) goes.
    while (m_count > 1 && newer(0).startFrame >= frame) {
        m_newest = (m_newest - 1 + kPieces) % kPieces;
        --m_count;
    }
    if (m_count == 1 && newer(0).startFrame >= frame) { // the path starts here: nothing to blend from
        reset(frame, position, velocity, direction);
        return;
    }
    const Vec3 from = positionAt(frame, sampleRate);
    const int64_t maxBlend = int64_t(kMaxBlendSeconds * sampleRate);
    if (frame != m_lastUpdateFrame) { // a second update at one frame replaces the first
        m_previousUpdateFrame = m_lastUpdateFrame;
        m_lastUpdateFrame = frame;
    }
    const int64_t blend = std::clamp<int64_t>(frame - m_previousUpdateFrame, 0, maxBlend);
    if (blend == 0 || from == position) {
        push(MotionPiece{frame, position, velocity, direction});
        return;
    }
    const double seconds = double(blend) / sampleRate;
    const Vec3 target = position + velocity * seconds;
    push(MotionPiece{frame, from, (target - from) * (1.0 / seconds), direction});
    push(MotionPiece{frame + blend, target, velocity, direction});
}

const MotionPiece& MotionTrack::pieceAt(int64_t frame) const noexcept {
    for (int i = 0; i < m_count - 1; ++i)
        if (newer(i).startFrame <= frame) return newer(i);
    return newer(m_count - 1);
}

Vec3 MotionTrack::positionAt(int64_t frame, double sampleRate) const noexcept {
    const MotionPiece& p = pieceAt(frame);
    return p.position + p.velocity * (double(frame - p.startFrame) / sampleRate);
}

namespace {

// The smallest u in (low, high] with speed u = |w + v u| (u >= 0), or -1. With a = speed^2 - |v|^2,
// b = -2 w.v, q = -|w|^2 that is a root of a u^2 + b u + q = 0.
double firstArrival(const Vec3& w, const Vec3& v, double speed, double low, double high) noexcept {
    const double a = speed * speed - dot(v, v), b = -2.0 * dot(w, v), q = -dot(w, w);
    double roots[2] = {-1.0, -1.0};
    if (a > 0.0) {
        // One root >= 0 (q <= 0), in the form that does not cancel.
        const double root = std::sqrt(std::max(0.0, b * b - 4.0 * a * q));
        roots[0] = b <= 0.0 ? (-b + root) / (2.0 * a) : (-2.0 * q) / (b + root);
    } else if (a == 0.0) {
        if (b != 0.0) roots[0] = -q / b;
    } else { // faster than sound on this piece: none, or two roots of one sign
        const double discriminant = b * b - 4.0 * a * q;
        if (discriminant >= 0.0) {
            const double root = std::sqrt(discriminant);
            roots[0] = (-b + root) / (2.0 * a);
            roots[1] = (-b - root) / (2.0 * a);
            if (roots[1] < roots[0]) std::swap(roots[0], roots[1]);
        }
    }
    for (const double u : roots)
        if (u >= 0.0 && u > low && u <= high) return u;
    return -1.0;
}

} // namespace

Emission MotionTrack::emission(int64_t frame, const Vec3& listener, double speed,
                               double sampleRate) const noexcept {
    // Newest piece that has begun by `frame`; then back in time. On each piece, u (seconds before `frame`)
    // runs over [low, high]: from where the next newer piece begins (or 0) to where this one begins (or
    // forever, for the oldest kept piece).
    int first = 0;
    while (first < m_count - 1 && newer(first).startFrame > frame)
        ++first;
    for (int i = first; i < m_count; ++i) {
        const MotionPiece& p = newer(i);
        const double sinceStart = double(frame - p.startFrame) / sampleRate;
        const double low = i == first ? 0.0 : double(frame - newer(i - 1).startFrame) / sampleRate;
        const double high = i == m_count - 1 ? std::numeric_limits<double>::infinity() : sinceStart;
        // w: from where this piece's line is at `frame` to the listener.
        const Vec3 w = listener - (p.position + p.velocity * sinceStart);
        double u = -1.0;
        const bool arrived =
            low == 0.0 ? dot(w, w) == 0.0 : speed * low - length(w + p.velocity * low) >= 0.0;
        if (arrived)
            u = low; // the path turned at `low`: the sound from just after the turn has already arrived
        else
            u = firstArrival(w, p.velocity, speed, low, high);
        if (u < 0.0) continue;
        u = std::min(u, kMaxDelaySeconds);
        return Emission{u, p.position + p.velocity * (sinceStart - u), p.direction};
    }
    const MotionPiece& oldest = newer(m_count - 1); // never arrives (faster than sound, receding): held
    const double since = double(frame - oldest.startFrame) / sampleRate - kMaxDelaySeconds;
    return Emission{kMaxDelaySeconds, oldest.position + oldest.velocity * since, oldest.direction};
}

} // namespace segue::detail
