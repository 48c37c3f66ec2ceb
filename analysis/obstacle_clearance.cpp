#include "analysis/obstacle_clearance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hfc::analysis {

namespace {

void check(const NominalTrack& track, const ClearanceWindow& w, const DiscObstacle& o, int samples) {
  if (track.empty()) throw std::invalid_argument("track: no pieces");
  for (std::size_t i = 0; i < track.size(); ++i) {
    const TrackPiece& p = track[i];
    const std::string at = "track[" + std::to_string(i) + "]";
    if (!std::isfinite(p.t0_s) || !(p.t0_s < p.t1_s)) throw std::invalid_argument(at + ": expected finite t0_s < t1_s");
    if (!p.p0_m.allFinite() || !p.v_m_s.allFinite()) throw std::invalid_argument(at + ": p0_m and v_m_s must be finite");
    if (i + 1 < track.size()) {
      if (!std::isfinite(p.t1_s) || track[i + 1].t0_s != p.t1_s) throw std::invalid_argument(at + ": the next piece must start when this one ends");
      const Eigen::Vector2d end = p.p0_m + p.v_m_s * (p.t1_s - p.t0_s);
      if ((track[i + 1].p0_m - end).norm() > 1e-9 * (1 + end.norm())) throw std::invalid_argument(at + ": the next piece must start where this one ends");
    }
  }
  if (!std::isfinite(w.from_s) || !(w.from_s <= w.to_s)) throw std::invalid_argument("window: expected finite from_s <= to_s");
  if (w.from_s < track.front().t0_s || w.to_s > track.back().t1_s) throw std::invalid_argument("window: outside the track's span");
  if (!w.offset_m.allFinite()) throw std::invalid_argument("window: offset_m must be finite");
  if (!std::isfinite(w.reach_m) || w.reach_m < 0) throw std::invalid_argument("window: reach_m must be finite and >= 0");
  if (!o.centre_m.allFinite() || !std::isfinite(o.radius_m) || o.radius_m < 0) throw std::invalid_argument("obstacle: centre_m finite, radius_m finite and >= 0");
  if (samples < 1) throw std::invalid_argument("samples: at least 1");
}

}  // namespace

Eigen::Vector2d track_at(const NominalTrack& track, double t) {
  // Scan from the end: the last piece whose start is at or before t.
  for (auto it = track.rbegin(); it != track.rend(); ++it)
    if (it->t0_s <= t) return it->p0_m + it->v_m_s * (t - it->t0_s);
  return track.front().p0_m;
}

WindowClearance window_clearance(const NominalTrack& track, const ClearanceWindow& w, const DiscObstacle& o, int samples) {
  check(track, w, o, samples);
  WindowClearance out;
  const Eigen::Vector2d c = o.centre_m - w.offset_m;  // the track's point against the obstacle moved by the offset
  double vmax = 0;
  // Closed form: per piece, the time of closest approach clamped into the piece's part of the window.
  for (const TrackPiece& p : track) {
    const double a = std::max(p.t0_s, w.from_s), b = std::min(p.t1_s, w.to_s);
    if (!(a <= b)) continue;
    vmax = std::max(vmax, p.v_m_s.norm());
    const double v2 = p.v_m_s.squaredNorm();
    double t = a;
    if (v2 > 0) t = std::clamp(p.t0_s + (c - p.p0_m).dot(p.v_m_s) / v2, a, b);
    const double d = (p.p0_m + p.v_m_s * (t - p.t0_s) - c).norm() - w.reach_m - o.radius_m;
    if (d < out.closed_m) out.closed_m = d, out.t_s = t;
  }
  // Sampling: evenly in time over the window; an unbounded window to past where the last piece passes closest
  // (beyond it the distance only grows) and past the closed form's time.
  double end = w.to_s;
  if (!std::isfinite(end)) {
    const TrackPiece& last = track.back();
    const double v2 = last.v_m_s.squaredNorm();
    const double closest = v2 > 0 ? last.t0_s + std::max(0.0, (c - last.p0_m).dot(last.v_m_s) / v2) : last.t0_s;
    end = std::max({w.from_s, last.t0_s, closest}) + 1.0;
  }
  const double step = (end - w.from_s) / samples;
  for (int i = 0; i <= samples; ++i) {
    const double t = i == samples ? end : w.from_s + step * i;
    out.sampled_m = std::min(out.sampled_m, (track_at(track, t) - c).norm() - w.reach_m - o.radius_m);
  }
  out.resolution_m = vmax * step / 2;
  const double slack = 1e-9 * (1 + std::abs(out.closed_m));
  if (!(out.sampled_m >= out.closed_m - slack && out.sampled_m <= out.closed_m + out.resolution_m + slack))
    throw std::logic_error("obstacle clearance: closed form " + std::to_string(out.closed_m) + " m and sampled " + std::to_string(out.sampled_m) +
                           " m (resolution " + std::to_string(out.resolution_m) + " m) disagree");
  return out;
}

}  // namespace hfc::analysis
