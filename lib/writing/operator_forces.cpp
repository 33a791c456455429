#include "writing/operator_forces.h"

#include <cmath>
#include <random>
#include <vector>

#include "core/config_fields.h"
#include "core/random.h"
#include "sim/pair.h"

namespace tempo::writing {

namespace {

// The pushes of a disturbed demonstration, drawn from their own generator so that the rest of the
// demonstration draws what it would undisturbed.
class PulsePush : public sim::StylusForce {
 public:
  PulsePush(const Disturbance& d, const WritingPlan& plan, uint64_t seed) : d_(d) {
    std::mt19937_64 rng(SplitMix64(seed ^ 0xd15707bedULL));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (double t = plan.onset_s(); t < plan.end_of_last_stroke_s(); t += d.interval_s) {
      const double start = t + (d.interval_s - d.pulse_s) * unit(rng);
      const double angle = 2.0 * M_PI * unit(rng);
      pulses_.push_back({start, Vec3(std::cos(angle), std::sin(angle), 0.0)});
    }
  }
  Vec3 Force(double t_s, const Vec3&, const Vec3&) override {
    for (const Pulse& p : pulses_)
      if (t_s >= p.start_s && t_s < p.start_s + d_.pulse_s)
        return d_.force_N * std::sin(M_PI * (t_s - p.start_s) / d_.pulse_s) * p.direction;
    return Vec3::Zero();
  }

 private:
  struct Pulse {
    double start_s;
    Vec3 direction;
  };
  Disturbance d_;
  std::vector<Pulse> pulses_;
};

nlohmann::json Vec(const Vec3& v) { return {v[0], v[1], v[2]}; }

Vec3 VecFrom(JsonReader& r, const char* key) {
  std::array<double, 3> a{};
  r.Read(key, a, Need::kRequired);
  return Vec3(a[0], a[1], a[2]);
}

}  // namespace

OperatorForces OperatorForcesOf(const WritingPlan& plan, const OperatorConfig& op, uint64_t seed) {
  return {plan,
          op.hand_stiffness_Npm,
          op.hand_damping_Nspm,
          op.lag_correction_s,
          op.lag_push_max_N,
          op.disturbance,
          seed};
}

std::unique_ptr<sim::StylusForce> Hand(const OperatorForces& f) {
  return std::make_unique<sim::ImpedanceHand<const WritingPlan&>>(
      f.plan, f.hand_stiffness_Npm, f.hand_damping_Nspm, f.lag_correction_s, f.lag_push_max_N);
}

std::unique_ptr<sim::StylusForce> Pushes(const OperatorForces& f) {
  if (f.disturbance.force_N <= 0.0) return nullptr;
  return std::make_unique<PulsePush>(f.disturbance, f.plan, f.seed);
}

nlohmann::json PlanToJson(const WritingPlan& p) {
  nlohmann::json segments = nlohmann::json::array();
  for (const PlanSegment& s : p.segments_) {
    nlohmann::json path = nlohmann::json::array();
    for (const Vec3& v : s.path) path.push_back(Vec(v));
    segments.push_back(
        {{"t0_s", s.t0_s}, {"t1_s", s.t1_s}, {"pen_down", s.pen_down}, {"path", path}, {"arc_m", s.arc_m}});
  }
  return {{"segments", segments},
          {"time_law", TimeLawName(p.time_law_)},
          {"start_stop_s", p.start_stop_s_},
          {"start_tip_m", Vec(p.start_tip_)},
          {"onset_s", p.onset_s_},
          {"end_s", p.end_s_},
          {"duration_s", p.duration_s_}};
}

WritingPlan PlanFromJson(JsonReader r) {
  WritingPlan p;
  const nlohmann::json* segments = r.Raw("segments", Need::kRequired);
  if (!segments->is_array()) r.Fail("segments", "expected an array, got " + Excerpt(*segments));
  for (size_t i = 0; i < segments->size(); ++i) {
    JsonReader s((*segments)[i], r.file(), r.PathOf("segments") + "/" + std::to_string(i));
    PlanSegment seg;
    s.Read("t0_s", seg.t0_s, Need::kRequired);
    s.Read("t1_s", seg.t1_s, Need::kRequired);
    s.Read("pen_down", seg.pen_down, Need::kRequired);
    s.Read("arc_m", seg.arc_m, Need::kRequired);
    const nlohmann::json* path = s.Raw("path", Need::kRequired);
    if (!path->is_array() || path->size() != seg.arc_m.size() || path->empty())
      s.Fail("path", "expected an array of as many points as arc_m, got " + Excerpt(*path));
    for (size_t k = 0; k < path->size(); ++k) {
      const nlohmann::json& v = (*path)[k];
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
        s.Fail("path", "expected points of 3 numbers, got " + Excerpt(v));
      seg.path.emplace_back(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    }
    s.Finish();
    p.segments_.push_back(std::move(seg));
  }
  FieldReader fields(r, Need::kRequired);
  EnumChoice(fields, "time_law", p.time_law_, TimeLawNames());
  r.Read("start_stop_s", p.start_stop_s_, Need::kRequired);
  p.start_tip_ = VecFrom(r, "start_tip_m");
  r.Read("onset_s", p.onset_s_, Need::kRequired);
  r.Read("end_s", p.end_s_, Need::kRequired);
  r.Read("duration_s", p.duration_s_, Need::kRequired);
  r.Finish();
  return p;
}

nlohmann::json OperatorForcesToJson(const OperatorForces& f) {
  return {{"plan", PlanToJson(f.plan)},
          {"hand",
           {{"stiffness_Npm", f.hand_stiffness_Npm},
            {"damping_Nspm", f.hand_damping_Nspm},
            {"lag_correction_s", f.lag_correction_s},
            {"lag_push_max_N", f.lag_push_max_N}}},
          {"disturbance",
           {{"force_N", f.disturbance.force_N},
            {"pulse_s", f.disturbance.pulse_s},
            {"interval_s", f.disturbance.interval_s}}},
          {"seed", f.seed}};
}

OperatorForces OperatorForcesFromJson(JsonReader r) {
  OperatorForces f;
  f.plan = PlanFromJson(r.Object("plan", Need::kRequired));
  JsonReader h = r.Object("hand", Need::kRequired);
  h.Read("stiffness_Npm", f.hand_stiffness_Npm, Need::kRequired);
  h.Read("damping_Nspm", f.hand_damping_Nspm, Need::kRequired);
  h.Read("lag_correction_s", f.lag_correction_s, Need::kRequired);
  h.Read("lag_push_max_N", f.lag_push_max_N, Need::kRequired);
  h.Finish();
  JsonReader d = r.Object("disturbance", Need::kRequired);
  d.Read("force_N", f.disturbance.force_N, Need::kRequired);
  d.Read("pulse_s", f.disturbance.pulse_s, Need::kRequired, Range::Positive());
  d.Read("interval_s", f.disturbance.interval_s, Need::kRequired, Range::Positive());
  d.Finish();
  const nlohmann::json* seed = r.Raw("seed", Need::kRequired);
  if (!seed->is_number_unsigned()) r.Fail("seed", "expected an unsigned integer, got " + Excerpt(*seed));
  f.seed = seed->get<uint64_t>();
  r.Finish();
  return f;
}

}  // namespace tempo::writing
