// Letter templates (data/letters/*.json): pen-down strokes in paper millimetres, u to the writer's right and
// v up the page, in the stroke order of docs/design.md ("The operator"). Segments are lines and circular
// arcs; the loader samples them into polylines no coarser than 0.25 mm.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace tempo::writing {

using Point2 = Eigen::Vector2d;
using Polyline = std::vector<Point2>;

struct LetterTemplate {
  std::string letter;
  double height_mm = 30.0;
  std::vector<Polyline> strokes;  // in writing order, each in writing direction
};

LetterTemplate LoadLetterTemplate(const std::string& file);
// data/letters/<letter>.json under `letters_dir` (relative to data/ unless absolute).
LetterTemplate LoadLetter(const std::string& letters_dir, const std::string& letter);

double PolylineLength(const Polyline& p);
// `count` points equally spaced in arc length (count >= 2).
Polyline ResampleByArcLength(const Polyline& p, int count);

}  // namespace tempo::writing
