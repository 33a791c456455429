#include "writing/letters.h"

#include <cmath>

#include "core/json_reader.h"
#include "core/version.h"

namespace tempo::writing {

namespace {

constexpr double kMaxSpacingMm = 0.25;

Point2 ReadPoint(JsonReader& r, const char* key) {
  std::array<double, 2> p{};
  r.Read(key, p, Need::kRequired, Range::Closed(-1000.0, 1000.0));
  return Point2(p[0], p[1]);
}

void AppendLine(Polyline& out, const Point2& to) {
  const Point2 from = out.back();
  const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / kMaxSpacingMm)));
  for (int i = 1; i <= n; ++i) out.push_back(from + (to - from) * (static_cast<double>(i) / n));
}

void AppendArc(Polyline& out, const Point2& center, double radius, double from_deg, double to_deg) {
  const double a0 = from_deg * M_PI / 180.0, a1 = to_deg * M_PI / 180.0;
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(a1 - a0) * radius / kMaxSpacingMm)));
  for (int i = 1; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    out.push_back(center + radius * Point2(std::cos(a), std::sin(a)));
  }
}

}  // namespace

LetterTemplate LoadLetterTemplate(const std::string& file) {
  const nlohmann::json j = JsonReader::ParseFile(file);
  JsonReader r(j, file);
  LetterTemplate t;
  r.Read("letter", t.letter, Need::kRequired);
  std::string description;
  r.Read("description", description, Need::kOptional);
  r.Read("height_mm", t.height_mm, Need::kRequired, Range{0.0, 1000.0, true});
  const nlohmann::json* strokes = r.Raw("strokes", Need::kRequired);
  if (!strokes->is_array() || strokes->empty()) r.Fail("strokes", "expected a non-empty array of strokes");
  for (size_t i = 0; i < strokes->size(); ++i) {
    JsonReader s((*strokes)[i], file, "/strokes/" + std::to_string(i));
    Polyline line{ReadPoint(s, "start")};
    const nlohmann::json* segments = s.Raw("segments", Need::kRequired);
    if (!segments->is_array() || segments->empty()) s.Fail("segments", "expected a non-empty array");
    for (size_t k = 0; k < segments->size(); ++k) {
      JsonReader seg((*segments)[k], file, s.PathOf("segments") + "/" + std::to_string(k));
      if (seg.Has("line")) {
        AppendLine(line, ReadPoint(seg, "line"));
      } else if (seg.Has("arc")) {
        JsonReader a = seg.Object("arc", Need::kRequired);
        const Point2 c = ReadPoint(a, "center");
        double radius = 0, from = 0, to = 0;
        a.Read("radius", radius, Need::kRequired,
               Range{0.0, 1000.0, true});  // as the points: mm, within the paper
        a.Read("from_deg", from, Need::kRequired, Range::Closed(-720, 720));
        a.Read("to_deg", to, Need::kRequired, Range::Closed(-720, 720));
        a.Finish();
        const Point2 start = c + radius * Point2(std::cos(from * M_PI / 180), std::sin(from * M_PI / 180));
        if ((start - line.back()).norm() > 0.01)
          a.Fail("from_deg", "the arc does not start where the stroke is (" + std::to_string(start.x()) +
                                 ", " + std::to_string(start.y()) + ")");
        AppendArc(line, c, radius, from, to);
      } else {
        seg.Fail("line", "expected a \"line\" or an \"arc\" segment");
      }
      seg.Finish();
    }
    s.Finish();
    t.strokes.push_back(std::move(line));
  }
  r.Finish();
  return t;
}

LetterTemplate LoadLetter(const std::string& letters_dir, const std::string& letter) {
  return LoadLetterTemplate(ResolveDataPath(letters_dir) + "/" + letter + ".json");
}

double PolylineLength(const Polyline& p) {
  double l = 0.0;
  for (size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

Polyline ResampleByArcLength(const Polyline& p, int count) {
  Polyline out;
  out.reserve(static_cast<size_t>(count));
  const double total = PolylineLength(p);
  if (p.size() < 2 || total <= 0.0) {
    out.assign(static_cast<size_t>(count), p.empty() ? Point2::Zero() : p.front());
    return out;
  }
  size_t seg = 1;
  double walked = 0.0;  // arc length at p[seg - 1]
  for (int k = 0; k < count; ++k) {
    const double target = total * k / (count - 1);
    while (seg < p.size() - 1 && walked + (p[seg] - p[seg - 1]).norm() < target) {
      walked += (p[seg] - p[seg - 1]).norm();
      ++seg;
    }
    const double len = (p[seg] - p[seg - 1]).norm();
    const double f = len > 0.0 ? std::clamp((target - walked) / len, 0.0, 1.0) : 0.0;
    out.push_back(p[seg - 1] + f * (p[seg] - p[seg - 1]));
  }
  return out;
}

}  // namespace tempo::writing
