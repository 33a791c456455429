// The simulated operator's plan: a letter template placed on the paper, time-scaled so that the whole
// letter (descent, strokes and pen-up moves) takes the completion-time command T, with seeded human
// variability. The plan is the moving target of the operator's hand.
//
// Timeline: idle_before_s at rest, then (motion onset) the descent onto the first stroke, the strokes and the
// pen-up moves between them, all within T; then the lift off the paper and a still tail. Each segment
// follows a smooth time law along its path (minimum jerk, or the steady law below), its duration
// proportional to its length plus a fixed overhead (a short move still takes time), scaled so that the
// durations add up to T.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <random>
#include <utility>
#include <vector>

#include "core/json_reader.h"
#include "writing/letters.h"

namespace tempo::writing {

using Vec3 = Eigen::Vector3d;

struct Variability {
  double completion_time_fraction = 0.03;  // sd of the whole letter's duration, fraction of T
  double segment_time_fraction = 0.05;     // sd of each segment's share of T
  double placement_mm = 1.0;               // sd of the letter's position on the paper
  double scale_fraction = 0.02;            // sd of the letter's size
  double stroke_offset_mm = 0.5;           // sd of each stroke's offset from its place
  double press_depth_fraction = 0.15;      // sd of how hard the operator presses
  double start_pose_rad = 0.01;            // sd of each joint of the start pose
};

// Disturbed demonstrations (DART, Laskey et al. 2017): while the letter is written, seeded pushes on the
// replica's stylus tip (as a person's finger would give, or the controller as a torque), each a half-sine of
// force_N peak in a random direction in the paper's plane lasting pulse_s, one in every interval_s from the
// first stroke's onset to the last stroke's end. The operator feels them through the bilateral law and
// corrects; the labels (the primary's response) are the correction. force_N = 0 (the default) is off.
struct Disturbance {
  double force_N = 0.0;
  double pulse_s = 0.2;
  double interval_s = 1.0;
};

// How the hand moves along a segment in its time. kMinimumJerk: one minimum-jerk bell stretched over the
// segment, whatever its duration. kSteady: the person starts and stops in start_stop_s whatever the
// segment's duration and keeps a steady speed between (a segment of up to 2 start_stop_s is one bell):
// arm movements are symmetric bells only near half a second; slower ones reach their speed early instead of
// stretching the bell (Nagasaki 1989, Exp Brain Res 74:319), and a person writing slowly keeps the pen
// moving (the paper: at low speeds "it is necessary to apply force to prevent the stroke from stopping").
enum class TimeLaw { kMinimumJerk, kSteady };
// Their names in configs and plans: "minimum_jerk", "steady" (for EnumChoice, core/config_fields.h).
const std::vector<std::pair<const char*, TimeLaw>>& TimeLawNames();
const char* TimeLawName(TimeLaw law);

// The fraction of a segment's path done at time t of its duration_s under the steady law: the speed rises
// from rest to V in ramp = min(start_stop_s, duration_s / 2) along the minimum-jerk polynomial
// (10 x^3 - 15 x^4 + 6 x^5, so the acceleration is continuous and zero at both ends of the ramp), stays V,
// and falls back likewise; V = 1 / (duration_s - ramp). 0 before the start, 1 after the end.
double SteadyProgress(double t_s, double duration_s, double start_stop_s);

struct OperatorConfig {
  double hand_stiffness_Npm = 200.0;
  double hand_damping_Nspm = 4.0;
  // A person pushes through a lag that lasts: where the pen sticks behind the planned point (stiction at
  // touch-down or at slow speed), the hand's push in the paper's plane grows by K e / lag_correction_s a
  // second, up to lag_push_max_N (human tracking as McRuer's crossover model: the operator adds the
  // integral action the task lacks, with a corner near the crossover of a few rad/s). The press into the
  // paper stays the impedance's. 0 (the default) is the plain impedance.
  double lag_correction_s = 0.0;
  double lag_push_max_N = 1.0;
  TimeLaw time_law = TimeLaw::kMinimumJerk;
  double start_stop_s = 0.25;   // the steady law's time to start and to stop (half of the symmetric 0.5 s)
  double press_depth_mm = 3.0;  // planned point below the paper during pen-down strokes
  double lift_height_mm = 4.0;  // planned point above the paper during pen-up moves
  double segment_overhead_mm = 6.0;
  double idle_before_s = 0.5;
  double tail_s = 1.0;
  std::array<double, 2> letter_center_m{0.215, 0.0};  // base-frame (x, y) of the letter's centre
  Variability variability;
  Disturbance disturbance;
};

struct PlanSegment {
  double t0_s = 0.0, t1_s = 0.0;
  bool pen_down = false;
  std::vector<Vec3> path;     // base frame, m
  std::vector<double> arc_m;  // cumulative arc length along path
};

class WritingPlan {
 public:
  Vec3 Target(double t_s) const;  // the planned stylus point at time t
  Vec3 operator()(double t_s) const { return Target(t_s); }

  double onset_s() const { return onset_s_; }
  double end_of_last_stroke_s() const { return end_s_; }
  double duration_s() const { return duration_s_; }
  double planned_completion_time_s() const { return end_s_ - onset_s_; }
  const std::vector<PlanSegment>& segments() const { return segments_; }
  const Vec3& start_tip() const { return start_tip_; }
  bool PenDownAt(double t_s) const;

 private:
  friend WritingPlan PlanLetter(const LetterTemplate&, double, const OperatorConfig&, double, const Vec3&,
                                std::mt19937_64&);
  friend nlohmann::json PlanToJson(const WritingPlan&);
  friend WritingPlan PlanFromJson(JsonReader);
  std::vector<PlanSegment> segments_;
  TimeLaw time_law_ = TimeLaw::kMinimumJerk;
  double start_stop_s_ = 0.25;
  Vec3 start_tip_ = Vec3::Zero();
  double onset_s_ = 0.0, end_s_ = 0.0, duration_s_ = 0.0;
};

// Paper millimetres (u right, v up) to the base frame at height z: v along +x (away from the robot),
// u along -y, so that the letter reads upright seen from above with x up the page.
Vec3 PaperToBase(const Point2& uv_mm, const std::array<double, 2>& center_m, double z_m);
Point2 BaseToPaper(const Vec3& p_m, const std::array<double, 2>& center_m);

// The plan as JSON (every double exactly) and back; PlanFromJson throws InputError at the reader's path.
nlohmann::json PlanToJson(const WritingPlan& plan);
WritingPlan PlanFromJson(JsonReader r);

// Plans `letter` in completion time T from the stylus at `start_tip` (already at rest above the paper),
// drawing the human variability from `rng`.
WritingPlan PlanLetter(const LetterTemplate& letter, double completion_time_s, const OperatorConfig& op,
                       double paper_height_m, const Vec3& start_tip, std::mt19937_64& rng);

}  // namespace tempo::writing
