// The letter judge: was the commanded letter written, in the template's stroke order, without stopping,
// recognisably and in time? Judged from the replica's pen trace alone (tip position and contact force), so
// the same judge serves demonstrations, imported logs and autonomous rollouts.
//
// 1. Pen-down strokes are the runs of contact (normal force above contact_force_N); gaps shorter than
//    merge_gap_s are bounces within one stroke; runs shorter than min_stroke_s or min_stroke_mm are dabs.
// 2. Completion time: from motion onset (the tip has moved onset_displacement_mm from where it started) to
//    the end of the last stroke.
// 3. Shapes are compared after normalising position and scale (bounding-box centre, larger side = 1), in
//    letter sizes. The letter as a whole (is it recognisable, which letter is it): `closest_points` (the
//    default) resamples the pen-down strokes and the template by arc length and takes, each way, the
//    shape_percentile-th percentile of every point's distance to the nearest point of the other, then the
//    larger of the two: a sloppy letter stays near its template, a missing part or extra ink does not, and
//    the stroke order does not count (the order check below judges it). `arc_length` (tempo's first
//    measure) pairs the two resamplings point by point in order. Single strokes, for the order check, are
//    always paired point by point, so that direction matters.
// 4. Verdict, first failing check wins: unfinished (no stroke, or past the time limit), not recognisable
//    (size), wrong letter (another template is nearer and within tolerance), wrong order (the strokes match
//    the template's strokes in another order or direction, or their number differs), unfinished (strokes
//    missing at the end, or the last one cut short), stall (inside a pen-down stroke the tip slower than a
//    fraction of the planned speed for too long), not recognisable (too far from the commanded letter).
//    Stalls are judged inside strokes only, away from their ends (by arc length): a writer slows to a stop
//    at the end of every stroke and, at touch-down, presses into the paper until friction lets go before
//    the pen moves; pauses there and between strokes show up as a late completion time instead.
#pragma once

#include <Eigen/Core>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config_fields.h"
#include "core/json_reader.h"
#include "writing/letters.h"

namespace tempo::judge {

struct JudgeConfig {
  double contact_force_N = 0.05;
  double merge_gap_s = 0.03;
  double min_stroke_s = 0.05;
  double min_stroke_mm = 1.0;
  double onset_displacement_mm = 0.5;
  int resample_points = 96;
  // The defaults are calibrated against people's judgements (docs/judge.md, tests/judge_labels/).
  std::string shape_measure = "closest_points";  // or "arc_length" (the first judge's)
  double shape_percentile = 80.0;                // closest_points: of the point distances, each way
  double shape_tolerance = 0.14;                 // distance to the commanded letter, letter sizes
  double stroke_tolerance = 0.15;                // per-stroke mean distance for the order check
  double size_ratio_min = 0.75;                  // letter size against the template's
  double size_ratio_max = 1.6;
  double last_stroke_min_fraction = 0.5;  // of the template's last stroke length
  double stall_speed_fraction = 0.1;      // of the planned mean writing speed
  double stall_speed_floor_mm_s = 3.0;
  double stall_min_s = 0.5;
  double stall_fraction_of_time = 0.0;  // allowed slow interval = max(stall_min_s, this x T)
  double stall_edge_fraction = 0.02;    // of each stroke's length at both ends, not judged for stalls
  double time_limit_factor = 2.0;       // the last stroke must end before factor x T + margin
  double time_limit_margin_s = 2.0;
  std::string letters_dir = "letters";
};

// The config's keys described once (core/config_fields.h): the reader, the writer and the schema test.
void DescribeJudgeConfig(Fields& fields, JudgeConfig& c);
JudgeConfig ReadJudgeConfig(JsonReader reader);
nlohmann::json JudgeConfigToJson(const JudgeConfig& c);

struct PenTrace {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> tip_m;
  std::vector<double> normal_force_N;
};

struct Stroke {
  size_t begin = 0, end = 0;  // samples [begin, end)
  double t_begin_s = 0.0, t_end_s = 0.0;
};

// Why a verdict is what it is: success, or the first failing check in the judge's order (docs/judge.md).
enum class Reason { kOk, kUnfinished, kNotRecognisable, kWrongLetter, kWrongOrder, kStall };
// Its name in every output: "ok", "unfinished", "not recognisable", "wrong letter", "wrong order", "stall".
const char* ReasonName(Reason r);
std::optional<Reason> ParseReason(const std::string& name);

struct Verdict {
  bool success = false;
  Reason reason = Reason::kUnfinished;
  std::string detail;
  double completion_time_s = 0.0;
  int strokes = 0;
  std::string nearest_letter;
  double shape_distance = 0.0;  // to the commanded letter
  double nearest_distance = 0.0;
  double longest_slow_s = 0.0;
  double size_ratio = 0.0;
  double contact_force_mean_N = 0.0;  // over pen-down samples
  // The three questions a person answers (docs/judge.md), each measured on its own whatever the reason:
  bool recognisable = false;  // the size in range, the commanded letter nearest and within shape_tolerance
  bool in_order = false;      // the template's number of strokes, each nearest its own template stroke
  bool stopped = false;       // inside a stroke, slower than the stall threshold for longer than allowed
  // Diagnostics, measured whatever the verdict (they decide nothing): where a rollout rests, presses, races
  // or loops.
  double rest_pen_down_s = 0.0;  // total time pen down and slower than the stall threshold
  double peak_force_N = 0.0;     // the largest normal force of the trace
  // Pen-down path length over the template's (at its own size): by onset + T (1 on schedule, below it
  // behind, above it ahead or looping), and in all.
  double progress_at_command = 0.0;
  double progress_end = 0.0;
};

nlohmann::json VerdictToJson(const Verdict& v);

std::vector<Stroke> SegmentStrokes(const PenTrace& trace, const JudgeConfig& c);
// From motion onset to the end of the last stroke; NaN without strokes.
double MeasureCompletionTime(const PenTrace& trace, const std::vector<Stroke>& strokes, const JudgeConfig& c);

class Judge {
 public:
  Judge(const JudgeConfig& config, const std::vector<writing::LetterTemplate>& letters);
  // Loads the templates of A, B and C from config.letters_dir.
  explicit Judge(const JudgeConfig& config);

  Verdict Evaluate(const PenTrace& trace, const std::string& task, double commanded_time_s) const;
  const JudgeConfig& config() const { return config_; }
  bool Knows(const std::string& letter) const { return letters_.count(letter) > 0; }

 private:
  struct Normalised {
    std::vector<writing::Polyline> strokes;  // normalised: bbox centre at 0, larger side 1
    double size_mm = 0.0;
    double length_mm = 0.0;
    std::vector<double> stroke_length_mm;
  };
  static Normalised Normalise(const std::vector<writing::Polyline>& strokes_mm);
  // Point by point along the arc length, in order: single strokes and the `arc_length` measure.
  double ShapeDistance(const std::vector<writing::Polyline>& a,
                       const std::vector<writing::Polyline>& b) const;
  // The letter as a whole, by config.shape_measure.
  double LetterDistance(const std::vector<writing::Polyline>& a,
                        const std::vector<writing::Polyline>& b) const;
  struct OrderCheck {
    bool in_order = false, recognisable_strokes = false;
    bool prefix = false;  // fewer strokes than the template, each matching the template's stroke in turn
    std::string detail;   // which strokes match another template stroke
  };
  OrderCheck CheckOrder(const Normalised& trace, const Normalised& tmpl) const;
  double LongestSlow(const PenTrace& trace, const std::vector<Stroke>& strokes, double threshold) const;
  void Diagnose(const PenTrace& trace, const std::vector<Stroke>& strokes, const Normalised& tmpl, double T,
                Verdict& v) const;
  // The written letter's size against the template's and its distance to each template: v's size_ratio,
  // shape_distance, nearest_letter, nearest_distance and recognisable.
  void MeasureShape(const Normalised& written, const std::string& task, const Normalised& tmpl,
                    Verdict& v) const;
  // What Evaluate measured, for the reasons in their order of precedence.
  struct Evidence {
    std::string task;
    double limit_s = 0.0;  // the time limit
    double size_mm = 0.0, template_mm = 0.0;
    bool size_ok = false, other_letter = false;
    size_t strokes = 0, template_strokes = 0;
    OrderCheck order;
    double last_mm = 0.0, last_template_mm = 0.0;  // the last stroke's length, the template's (scaled)
    double slow_mm_per_s = 0.0, allowed_slow_s = 0.0;
  };
  // v with the first failing reason of `e` (unfinished, not recognisable, wrong letter, wrong order, stall),
  // or success.
  Verdict FirstFailure(Verdict v, const Evidence& e) const;

  JudgeConfig config_;
  std::map<std::string, Normalised> letters_;
};

}  // namespace tempo::judge
