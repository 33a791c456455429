#include "judge/judge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "writing/plan.h"

namespace tempo::judge {

using writing::Point2;
using writing::Polyline;

namespace {

std::string Fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// The pen-down strokes, in order, resampled as one sequence by their arc length (jumps between strokes
// count nothing), `count` points.
Polyline ResampleStrokes(const std::vector<Polyline>& strokes, int count) {
  std::vector<Point2> pts;
  std::vector<double> arc;
  double walked = 0.0;
  for (const Polyline& s : strokes) {
    for (size_t i = 0; i < s.size(); ++i) {
      if (i > 0) walked += (s[i] - s[i - 1]).norm();
      pts.push_back(s[i]);
      arc.push_back(walked);
    }
  }
  Polyline out;
  if (pts.empty()) return out;
  const double total = walked;
  size_t j = 0;
  for (int k = 0; k < count; ++k) {
    const double target = total * k / std::max(1, count - 1);
    while (j + 1 < pts.size() && arc[j + 1] < target) ++j;
    if (j + 1 >= pts.size()) {
      out.push_back(pts.back());
      continue;
    }
    const double len = arc[j + 1] - arc[j];
    const double f = len > 0.0 ? std::clamp((target - arc[j]) / len, 0.0, 1.0) : 0.0;
    out.push_back(pts[j] + f * (pts[j + 1] - pts[j]));
  }
  return out;
}

// The p-th percentile (0..100, linear between ranks) of every point of `from`'s distance to the nearest
// point of `to`.
double ClosestPointPercentile(const Polyline& from, const Polyline& to, double p) {
  std::vector<double> d;
  d.reserve(from.size());
  for (const Point2& a : from) {
    double best = std::numeric_limits<double>::infinity();
    for (const Point2& b : to) best = std::min(best, (a - b).squaredNorm());
    d.push_back(std::sqrt(best));
  }
  if (d.empty()) return 0.0;
  std::sort(d.begin(), d.end());
  const double rank = p / 100.0 * static_cast<double>(d.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, d.size() - 1);
  return d[lo] + (rank - static_cast<double>(lo)) * (d[hi] - d[lo]);
}

}  // namespace

void DescribeJudgeConfig(Fields& f, JudgeConfig& c) {
  f.Number("contact_force_N", c.contact_force_N, Range::Positive());
  f.Number("merge_gap_s", c.merge_gap_s, Range::Closed(0.0, 1.0));
  f.Number("min_stroke_s", c.min_stroke_s, Range::Closed(0.0, 5.0));
  f.Number("min_stroke_mm", c.min_stroke_mm, Range::Closed(0.0, 50.0));
  f.Number("onset_displacement_mm", c.onset_displacement_mm, Range::Positive());
  f.Integer("resample_points", c.resample_points, Range::Closed(8, 10000));
  f.Text("shape_measure", c.shape_measure);
  f.Require(c.shape_measure == "closest_points" || c.shape_measure == "arc_length", "shape_measure",
            "expected \"closest_points\" or \"arc_length\", got \"" + c.shape_measure + "\"");
  f.Number("shape_percentile", c.shape_percentile, Range::Closed(0.0, 100.0));
  f.Number("shape_tolerance", c.shape_tolerance, Range::Positive());
  f.Number("stroke_tolerance", c.stroke_tolerance, Range::Positive());
  f.Number("size_ratio_min", c.size_ratio_min, Range::Positive());
  f.Number("size_ratio_max", c.size_ratio_max, Range::Positive());
  f.Number("last_stroke_min_fraction", c.last_stroke_min_fraction, Range::Closed(0.0, 1.0));
  f.Number("stall_speed_fraction", c.stall_speed_fraction, Range::Closed(0.0, 1.0));
  f.Number("stall_speed_floor_mm_s", c.stall_speed_floor_mm_s, Range::NonNegative());
  f.Number("stall_min_s", c.stall_min_s, Range::Positive());
  f.Number("stall_fraction_of_time", c.stall_fraction_of_time, Range::Closed(0.0, 1.0));
  f.Number("stall_edge_fraction", c.stall_edge_fraction, Range::Closed(0.0, 0.45));
  f.Number("time_limit_factor", c.time_limit_factor, Range::Closed(1.0, 100.0));
  f.Number("time_limit_margin_s", c.time_limit_margin_s, Range::NonNegative());
  // letters_dir is the record config's (record_config.cpp): one set of templates for the operator and the
  // judge, so a judge's own would be overwritten.
  f.Require(
      c.size_ratio_min < c.size_ratio_max, "size_ratio_max",
      "expected more than size_ratio_min (" + Fmt(c.size_ratio_min) + "), got " + Fmt(c.size_ratio_max));
}

JudgeConfig ReadJudgeConfig(JsonReader r) {
  JudgeConfig c;
  FieldReader fields(r);
  DescribeJudgeConfig(fields, c);
  r.Finish();
  return c;
}

nlohmann::json JudgeConfigToJson(const JudgeConfig& c) {
  nlohmann::json j = nlohmann::json::object();
  FieldWriter fields(j);
  JudgeConfig copy = c;
  DescribeJudgeConfig(fields, copy);
  return j;
}

namespace {
constexpr std::pair<Reason, const char*> kReasonNames[] = {{Reason::kOk, "ok"},
                                                           {Reason::kUnfinished, "unfinished"},
                                                           {Reason::kNotRecognisable, "not recognisable"},
                                                           {Reason::kWrongLetter, "wrong letter"},
                                                           {Reason::kWrongOrder, "wrong order"},
                                                           {Reason::kStall, "stall"}};
}  // namespace

const char* ReasonName(Reason r) {
  for (const auto& [value, name] : kReasonNames)
    if (value == r) return name;
  return "?";
}

std::optional<Reason> ParseReason(const std::string& name) {
  for (const auto& [value, n] : kReasonNames)
    if (name == n) return value;
  return std::nullopt;
}

nlohmann::json VerdictToJson(const Verdict& v) {
  return {{"success", v.success},
          {"reason", ReasonName(v.reason)},
          {"detail", v.detail},
          {"completion_time_s",
           std::isfinite(v.completion_time_s) ? nlohmann::json(v.completion_time_s) : nlohmann::json()},
          {"strokes", v.strokes},
          {"recognisable", v.recognisable},
          {"in_order", v.in_order},
          {"stopped", v.stopped},
          {"nearest_letter", v.nearest_letter},
          {"shape_distance", v.shape_distance},
          {"nearest_distance", v.nearest_distance},
          {"longest_slow_s", v.longest_slow_s},
          {"size_ratio", v.size_ratio},
          {"contact_force_mean_N", v.contact_force_mean_N},
          {"rest_pen_down_s", v.rest_pen_down_s},
          {"peak_force_N", v.peak_force_N},
          {"progress_at_command", v.progress_at_command},
          {"progress_end", v.progress_end}};
}

std::vector<Stroke> SegmentStrokes(const PenTrace& tr, const JudgeConfig& c) {
  std::vector<Stroke> runs;
  const size_t n = tr.t_s.size();
  size_t i = 0;
  while (i < n) {
    if (tr.normal_force_N[i] <= c.contact_force_N) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < n && tr.normal_force_N[j] > c.contact_force_N) ++j;
    Stroke s{i, j, tr.t_s[i], tr.t_s[j - 1]};
    if (!runs.empty() && s.t_begin_s - runs.back().t_end_s <= c.merge_gap_s) {
      runs.back().end = j;
      runs.back().t_end_s = s.t_end_s;
    } else {
      runs.push_back(s);
    }
    i = j;
  }
  std::vector<Stroke> strokes;
  for (const Stroke& s : runs) {
    double length = 0.0;
    for (size_t k = s.begin + 1; k < s.end; ++k) length += (tr.tip_m[k] - tr.tip_m[k - 1]).head<2>().norm();
    if (s.t_end_s - s.t_begin_s >= c.min_stroke_s && length * 1e3 >= c.min_stroke_mm) strokes.push_back(s);
  }
  return strokes;
}

namespace {

// The motion's onset: the first sample whose tip is onset_displacement_mm from the first's (the first
// sample's time if none is).
double MotionOnset(const PenTrace& tr, const JudgeConfig& c) {
  for (size_t i = 0; i < tr.t_s.size(); ++i)
    if ((tr.tip_m[i] - tr.tip_m[0]).norm() * 1e3 > c.onset_displacement_mm) return tr.t_s[i];
  return tr.t_s.front();
}

}  // namespace

double MeasureCompletionTime(const PenTrace& tr, const std::vector<Stroke>& strokes, const JudgeConfig& c) {
  if (strokes.empty() || tr.t_s.empty()) return std::numeric_limits<double>::quiet_NaN();
  return strokes.back().t_end_s - MotionOnset(tr, c);
}

Judge::Normalised Judge::Normalise(const std::vector<Polyline>& strokes) {
  Normalised n;
  Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Polyline& s : strokes)
    for (const Point2& p : s) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  const Point2 center = 0.5 * (lo + hi);
  n.size_mm = std::max((hi - lo).maxCoeff(), 1e-9);
  for (const Polyline& s : strokes) {
    Polyline q;
    q.reserve(s.size());
    for (const Point2& p : s) q.push_back((p - center) / n.size_mm);
    n.stroke_length_mm.push_back(writing::PolylineLength(s));
    n.length_mm += n.stroke_length_mm.back();
    n.strokes.push_back(std::move(q));
  }
  return n;
}

Judge::Judge(const JudgeConfig& config, const std::vector<writing::LetterTemplate>& letters)
    : config_(config) {
  for (const auto& t : letters) letters_[t.letter] = Normalise(t.strokes);
}

Judge::Judge(const JudgeConfig& config)
    : Judge(config,
            {writing::LoadLetter(config.letters_dir, "A"), writing::LoadLetter(config.letters_dir, "B"),
             writing::LoadLetter(config.letters_dir, "C")}) {}

double Judge::ShapeDistance(const std::vector<Polyline>& a, const std::vector<Polyline>& b) const {
  const Polyline ra = ResampleStrokes(a, config_.resample_points);
  const Polyline rb = ResampleStrokes(b, config_.resample_points);
  double sum = 0.0;
  for (size_t k = 0; k < ra.size(); ++k) sum += (ra[k] - rb[k]).norm();
  return sum / static_cast<double>(ra.size());
}

double Judge::LetterDistance(const std::vector<Polyline>& a, const std::vector<Polyline>& b) const {
  if (config_.shape_measure == "arc_length") return ShapeDistance(a, b);
  // Each side resampled at resample_points, matched against the other resampled four times as densely, so
  // that the spacing of the points adds at most 1/8 of it to a distance.
  const int n = config_.resample_points;
  const Polyline ra = ResampleStrokes(a, n), rb = ResampleStrokes(b, n);
  const Polyline da = ResampleStrokes(a, 4 * n), db = ResampleStrokes(b, 4 * n);
  return std::max(ClosestPointPercentile(ra, db, config_.shape_percentile),
                  ClosestPointPercentile(rb, da, config_.shape_percentile));
}

// The order check: as many strokes as the template, each nearer its own template stroke (forward) than any
// other or reversed one. `recognisable_strokes`: every stroke within stroke_tolerance of some template
// stroke.
Judge::OrderCheck Judge::CheckOrder(const Normalised& trace, const Normalised& tmpl) const {
  OrderCheck o;
  const size_t n = trace.strokes.size(), m = tmpl.strokes.size();
  if (n != m) {
    o.prefix = n < m;
    for (size_t i = 0; i < std::min(n, m); ++i)
      o.prefix = o.prefix && ShapeDistance({trace.strokes[i]}, {tmpl.strokes[i]}) < config_.stroke_tolerance;
    return o;
  }
  o.in_order = true;
  o.recognisable_strokes = true;
  for (size_t i = 0; i < n; ++i) {
    const double own = ShapeDistance({trace.strokes[i]}, {tmpl.strokes[i]});
    double best = std::numeric_limits<double>::infinity();
    std::string best_name;
    for (size_t j = 0; j < m; ++j)
      for (int reversed = 0; reversed < 2; ++reversed) {
        if (j == i && !reversed) continue;
        Polyline t = tmpl.strokes[j];
        if (reversed) std::reverse(t.begin(), t.end());
        const double d = ShapeDistance({trace.strokes[i]}, {t});
        if (d < best) {
          best = d;
          best_name = "template stroke " + std::to_string(j + 1) + (reversed ? " reversed" : "");
        }
      }
    if (best < own) {
      o.in_order = false;
      o.detail +=
          (o.detail.empty() ? "" : "; ") + ("stroke " + std::to_string(i + 1) + " matches " + best_name);
    }
    o.recognisable_strokes = o.recognisable_strokes && std::min(best, own) < config_.stroke_tolerance;
  }
  return o;
}

namespace {

// Samples each side of a 20 ms central difference at the trace's rate (10 at 1 kHz), so that speeds and
// lengths do not depend on the rate.
int HalfWindow(const PenTrace& tr) {
  const double dt = (tr.t_s.back() - tr.t_s.front()) / static_cast<double>(tr.t_s.size() - 1);
  return dt > 0.0 ? std::max(1, static_cast<int>(std::lround(0.01 / dt))) : 1;
}

// The tip's speed at sample k, mm/s, by the central difference over k - w .. k + w.
double TipSpeedMmS(const PenTrace& tr, size_t k, size_t w) {
  return (tr.tip_m[k + w] - tr.tip_m[k - w]).norm() * 1e3 / (tr.t_s[k + w] - tr.t_s[k - w]);
}

double StallThreshold(const JudgeConfig& c, double template_length_mm, double T) {
  return std::max(c.stall_speed_fraction * template_length_mm / T, c.stall_speed_floor_mm_s);
}

}  // namespace

// Inside a stroke, away from its ends (by arc length), the longest time the tip is slower than `threshold`.
double Judge::LongestSlow(const PenTrace& tr, const std::vector<Stroke>& strokes, double threshold) const {
  const int w = HalfWindow(tr);
  double longest = 0.0;
  for (const Stroke& st : strokes) {
    if (st.end - st.begin < 2) continue;
    std::vector<double> arc(st.end - st.begin, 0.0);
    for (size_t k = st.begin + 1; k < st.end; ++k)
      arc[k - st.begin] = arc[k - 1 - st.begin] + (tr.tip_m[k] - tr.tip_m[k - 1]).head<2>().norm();
    const double lo = config_.stall_edge_fraction * arc.back(), hi = arc.back() - lo;
    double slow_since = -1.0;
    for (size_t k = std::max(st.begin, static_cast<size_t>(w));
         k < st.end && k + static_cast<size_t>(w) < tr.t_s.size(); ++k) {
      if (arc[k - st.begin] < lo || arc[k - st.begin] > hi) {
        slow_since = -1.0;
        continue;
      }
      const double speed = TipSpeedMmS(tr, k, static_cast<size_t>(w));
      if (speed < threshold) {
        if (slow_since < 0.0) slow_since = tr.t_s[k];
        longest = std::max(longest, tr.t_s[k] - slow_since);
      } else {
        slow_since = -1.0;
      }
    }
  }
  return longest;
}

void Judge::Diagnose(const PenTrace& tr, const std::vector<Stroke>& strokes, const Normalised& tmpl, double T,
                     Verdict& v) const {
  if (tr.t_s.size() < 2) return;
  for (double f : tr.normal_force_N) v.peak_force_N = std::max(v.peak_force_N, f);
  const size_t n = tr.t_s.size();
  const auto w = static_cast<size_t>(HalfWindow(tr));
  const double threshold = StallThreshold(config_, tmpl.length_mm, T);
  for (size_t k = w; k + w < n; ++k) {
    if (tr.normal_force_N[k] <= config_.contact_force_N) continue;
    if (TipSpeedMmS(tr, k, w) < threshold) v.rest_pen_down_s += 0.5 * (tr.t_s[k + 1] - tr.t_s[k - 1]);
  }
  const double onset = MotionOnset(tr, config_);
  // Lengths over steps of the half window (10 ms), not of samples, so that the sensors' quantisation does
  // not add up to a length of its own.
  double drawn = 0.0, by_command = 0.0;
  for (const Stroke& s : strokes)
    for (size_t k = s.begin + w; k < s.end; k += w) {
      const double step = (tr.tip_m[k] - tr.tip_m[k - w]).head<2>().norm() * 1e3;
      drawn += step;
      if (tr.t_s[k] <= onset + T) by_command += step;
    }
  v.progress_at_command = by_command / tmpl.length_mm;
  v.progress_end = drawn / tmpl.length_mm;
}

namespace {

// The pen-down strokes on the paper (mm), and the mean normal force over them.
std::vector<writing::Polyline> OnPaper(const PenTrace& tr, const std::vector<Stroke>& strokes,
                                       double& force_mean_N) {
  double force_sum = 0.0;
  size_t force_n = 0;
  std::vector<writing::Polyline> paper;
  for (const Stroke& s : strokes) {
    writing::Polyline p;
    for (size_t k = s.begin; k < s.end; ++k) {
      p.push_back(writing::BaseToPaper(tr.tip_m[k], {0.0, 0.0}));
      force_sum += tr.normal_force_N[k];
      ++force_n;
    }
    paper.push_back(std::move(p));
  }
  force_mean_N = force_sum / static_cast<double>(force_n);
  return paper;
}

}  // namespace

void Judge::MeasureShape(const Normalised& written, const std::string& task, const Normalised& tmpl,
                         Verdict& v) const {
  const JudgeConfig& c = config_;
  v.size_ratio = written.size_mm / tmpl.size_mm;
  v.nearest_distance = std::numeric_limits<double>::infinity();
  for (const auto& [letter, t] : letters_) {
    const double d = LetterDistance(written.strokes, t.strokes);
    if (letter == task) v.shape_distance = d;
    if (d < v.nearest_distance) {
      v.nearest_distance = d;
      v.nearest_letter = letter;
    }
  }
  const bool size_ok = v.size_ratio >= c.size_ratio_min && v.size_ratio <= c.size_ratio_max;
  v.recognisable = size_ok && v.nearest_letter == task && v.shape_distance <= c.shape_tolerance;
}

Verdict Judge::Evaluate(const PenTrace& trace, const std::string& task, double commanded_time_s) const {
  const double T = commanded_time_s;
  const JudgeConfig& c = config_;
  Verdict v;
  const auto it = letters_.find(task);
  if (it == letters_.end()) {
    v.reason = Reason::kNotRecognisable;
    v.detail = "no template for task " + task;
    return v;
  }
  const Normalised& tmpl = it->second;

  // Measure everything first (each of the three questions on its own), then give the first failing reason.
  const std::vector<Stroke> strokes = SegmentStrokes(trace, c);
  v.strokes = static_cast<int>(strokes.size());
  v.completion_time_s = MeasureCompletionTime(trace, strokes, c);
  Diagnose(trace, strokes, tmpl, T, v);
  if (strokes.empty()) {
    v.reason = Reason::kUnfinished;
    v.detail = "no pen-down stroke";
    return v;
  }
  const std::vector<writing::Polyline> paper = OnPaper(trace, strokes, v.contact_force_mean_N);
  const Normalised written = Normalise(paper);
  MeasureShape(written, task, tmpl, v);
  Evidence e;
  e.task = task;
  e.limit_s = c.time_limit_factor * T + c.time_limit_margin_s;
  e.size_mm = written.size_mm;
  e.template_mm = tmpl.size_mm;
  e.size_ok = v.size_ratio >= c.size_ratio_min && v.size_ratio <= c.size_ratio_max;
  e.other_letter = v.nearest_letter != task && v.nearest_distance < c.shape_tolerance;
  e.order = CheckOrder(written, tmpl);
  v.in_order = e.order.in_order;
  e.strokes = written.strokes.size();
  e.template_strokes = tmpl.strokes.size();
  e.last_mm = writing::PolylineLength(paper.back());
  e.last_template_mm = tmpl.stroke_length_mm.back() * v.size_ratio;
  e.slow_mm_per_s = StallThreshold(c, tmpl.length_mm, T);
  e.allowed_slow_s = std::max(c.stall_min_s, c.stall_fraction_of_time * T);
  v.longest_slow_s = LongestSlow(trace, strokes, e.slow_mm_per_s);
  v.stopped = v.longest_slow_s > e.allowed_slow_s;
  return FirstFailure(std::move(v), e);
}

Verdict Judge::FirstFailure(Verdict v, const Evidence& e) const {
  const JudgeConfig& c = config_;
  const auto fail = [&](Reason reason, const std::string& detail) {
    v.success = false;
    v.reason = reason;
    v.detail = detail;
    return v;
  };
  const size_t n = e.strokes, m = e.template_strokes;
  if (v.completion_time_s > e.limit_s)
    return fail(Reason::kUnfinished, "the last stroke ends " + Fmt(v.completion_time_s) +
                                         " s after onset, past the limit of " + Fmt(e.limit_s) + " s");
  if (!e.size_ok)
    return fail(Reason::kNotRecognisable, "the letter is " + Fmt(e.size_mm) + " mm, the template " +
                                              Fmt(e.template_mm) + " mm (ratio " + Fmt(v.size_ratio) + ")");
  if (e.other_letter)
    return fail(Reason::kWrongLetter, "the trace is nearest to " + v.nearest_letter + " (" +
                                          Fmt(v.nearest_distance) + " vs " + Fmt(v.shape_distance) + " to " +
                                          e.task + ")");
  if (n == m && !e.order.in_order && e.order.recognisable_strokes)
    return fail(Reason::kWrongOrder, e.order.detail);
  if (n > m)
    return fail(Reason::kWrongOrder, std::to_string(n) + " strokes, the letter has " + std::to_string(m));
  if (n < m && e.order.prefix)
    return fail(Reason::kUnfinished, std::to_string(n) + " of " + std::to_string(m) + " strokes written");
  if (n < m)
    return fail(Reason::kNotRecognisable,
                std::to_string(n) + " strokes that do not match the letter's first strokes");
  if (e.last_mm < c.last_stroke_min_fraction * e.last_template_mm)
    return fail(Reason::kUnfinished,
                "the last stroke is " + Fmt(e.last_mm) + " mm of " + Fmt(e.last_template_mm) + " mm");
  if (v.stopped)
    return fail(Reason::kStall, "inside a stroke the tip moved slower than " + Fmt(e.slow_mm_per_s) +
                                    " mm/s for " + Fmt(v.longest_slow_s) + " s (allowed " +
                                    Fmt(e.allowed_slow_s) + " s)");
  if (v.shape_distance > c.shape_tolerance)
    return fail(Reason::kNotRecognisable, "distance to " + e.task + " is " + Fmt(v.shape_distance) +
                                              " letter sizes (" + c.shape_measure + ", tolerance " +
                                              Fmt(c.shape_tolerance) + ")");
  v.success = true;
  v.reason = Reason::kOk;
  return v;
}

}  // namespace tempo::judge
