#include "writing/plan.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "sim/waypoints.h"

namespace tempo::writing {

namespace {

PlanSegment MakeSegment(std::vector<Vec3> path, bool pen_down) {
  PlanSegment s;
  s.pen_down = pen_down;
  s.path = std::move(path);
  s.arc_m.resize(s.path.size());
  s.arc_m[0] = 0.0;
  for (size_t i = 1; i < s.path.size(); ++i) s.arc_m[i] = s.arc_m[i - 1] + (s.path[i] - s.path[i - 1]).norm();
  return s;
}

Vec3 PointAtArc(const PlanSegment& s, double arc) {
  if (s.path.size() == 1 || arc <= 0.0) return s.path.front();
  const auto it = std::lower_bound(s.arc_m.begin(), s.arc_m.end(), arc);
  if (it == s.arc_m.end()) return s.path.back();
  const size_t i = static_cast<size_t>(it - s.arc_m.begin());
  if (i == 0) return s.path.front();
  const double len = s.arc_m[i] - s.arc_m[i - 1];
  const double f = len > 0.0 ? (arc - s.arc_m[i - 1]) / len : 1.0;
  return s.path[i - 1] + f * (s.path[i] - s.path[i - 1]);
}

}  // namespace

const std::vector<std::pair<const char*, TimeLaw>>& TimeLawNames() {
  static const std::vector<std::pair<const char*, TimeLaw>> names{{"minimum_jerk", TimeLaw::kMinimumJerk},
                                                                  {"steady", TimeLaw::kSteady}};
  return names;
}

const char* TimeLawName(TimeLaw law) {
  for (const auto& [name, value] : TimeLawNames())
    if (value == law) return name;
  return "?";
}

double SteadyProgress(double t, double duration, double start_stop) {
  assert(duration > 0.0 && start_stop > 0.0);
  if (t <= 0.0) return 0.0;
  if (t >= duration) return 1.0;
  const double ramp = std::min(start_stop, 0.5 * duration);
  const double speed = 1.0 / (duration - ramp);
  // The path done in a ramp's first x (0..1): ramp V times the integral of the minimum-jerk polynomial,
  // 2.5 x^4 - 3 x^5 + x^6 (one half at x = 1).
  const auto ramp_path = [&](double x) { return speed * ramp * x * x * x * x * (2.5 - 3.0 * x + x * x); };
  if (t < ramp) return ramp_path(t / ramp);
  if (t > duration - ramp) return 1.0 - ramp_path((duration - t) / ramp);
  return speed * (0.5 * ramp + (t - ramp));
}

Vec3 PaperToBase(const Point2& uv, const std::array<double, 2>& center, double z) {
  return Vec3(center[0] + 1e-3 * uv.y(), center[1] - 1e-3 * uv.x(), z);
}

Point2 BaseToPaper(const Vec3& p, const std::array<double, 2>& center) {
  return Point2(-(p.y() - center[1]) * 1e3, (p.x() - center[0]) * 1e3);
}

WritingPlan PlanLetter(const LetterTemplate& letter, double completion_time_s, const OperatorConfig& op,
                       double paper_height_m, const Vec3& start_tip, std::mt19937_64& rng) {
  const double T = completion_time_s, paper_z = paper_height_m;
  assert(T > 0.0 && !letter.strokes.empty());
  std::normal_distribution<double> normal(0.0, 1.0);
  const Variability& var = op.variability;
  const double scale = 1.0 + var.scale_fraction * normal(rng);
  std::array<double, 2> center = op.letter_center_m;
  center[0] += 1e-3 * var.placement_mm * normal(rng);
  center[1] += 1e-3 * var.placement_mm * normal(rng);
  const double press = 1e-3 * op.press_depth_mm * std::max(0.3, 1.0 + var.press_depth_fraction * normal(rng));
  const double z_down = paper_z - press;
  const double z_up = paper_z + 1e-3 * op.lift_height_mm;

  // Strokes on the paper with the operator's offsets.
  std::vector<std::vector<Vec3>> strokes;
  for (const Polyline& s : letter.strokes) {
    const Point2 offset(var.stroke_offset_mm * normal(rng), var.stroke_offset_mm * normal(rng));
    std::vector<Vec3> path;
    path.reserve(s.size());
    for (const Point2& p : s) path.push_back(PaperToBase(scale * p + offset, center, z_down));
    strokes.push_back(std::move(path));
  }

  WritingPlan plan;
  plan.start_tip_ = start_tip;
  plan.time_law_ = op.time_law;
  plan.start_stop_s_ = op.start_stop_s;
  std::vector<PlanSegment> segs;
  segs.push_back(
      MakeSegment({start_tip, Vec3(strokes[0][0].x(), strokes[0][0].y(), z_up), strokes[0][0]}, false));
  for (size_t i = 0; i < strokes.size(); ++i) {
    if (i > 0) {
      const Vec3 a = strokes[i - 1].back(), b = strokes[i][0];
      segs.push_back(MakeSegment({a, Vec3(a.x(), a.y(), z_up), Vec3(b.x(), b.y(), z_up), b}, false));
    }
    segs.push_back(MakeSegment(strokes[i], true));
  }
  // Durations: length plus overhead, jittered, scaled to the jittered completion time.
  const double total_time = T * std::max(0.5, 1.0 + var.completion_time_fraction * normal(rng));
  std::vector<double> weights;
  double sum = 0.0;
  for (const PlanSegment& s : segs) {
    const double w = (s.arc_m.back() * 1e3 + op.segment_overhead_mm) *
                     std::max(0.5, 1.0 + var.segment_time_fraction * normal(rng));
    weights.push_back(w);
    sum += w;
  }
  double t = op.idle_before_s;
  plan.onset_s_ = t;
  for (size_t i = 0; i < segs.size(); ++i) {
    segs[i].t0_s = t;
    t += total_time * weights[i] / sum;
    segs[i].t1_s = t;
  }
  plan.end_s_ = t;
  // The lift off the paper after the last stroke, then the still tail.
  const Vec3 last = strokes.back().back();
  PlanSegment lift = MakeSegment({last, Vec3(last.x(), last.y(), z_up)}, false);
  lift.t0_s = t;
  lift.t1_s = t + 0.3;
  segs.push_back(std::move(lift));
  plan.duration_s_ = segs.back().t1_s + op.tail_s;
  plan.segments_ = std::move(segs);
  return plan;
}

Vec3 WritingPlan::Target(double t) const {
  if (t <= segments_.front().t0_s) return start_tip_;
  for (const PlanSegment& s : segments_) {
    if (t >= s.t1_s) continue;
    const double duration = s.t1_s - s.t0_s;
    const double done = time_law_ == TimeLaw::kSteady ? SteadyProgress(t - s.t0_s, duration, start_stop_s_)
                                                      : sim::MinimumJerk((t - s.t0_s) / duration);
    return PointAtArc(s, s.arc_m.back() * done);
  }
  return segments_.back().path.back();
}

bool WritingPlan::PenDownAt(double t) const {
  for (const PlanSegment& s : segments_)
    if (t >= s.t0_s && t < s.t1_s) return s.pen_down;
  return false;
}

}  // namespace tempo::writing
