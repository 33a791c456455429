// Synthetic recordings for tests: values that say where they came from.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "data/recording.h"

namespace tempo::testing_data {

// A demonstration at `rate_hz`: still for 0.5 s, a 2 s move of joint 1 by 0.2 rad, still for 1.5 s. The
// primary's joint 2 velocity holds the sample index, so that a target tells which sample it came from.
inline data::Demonstration SyntheticDemo(const std::string& task, double time_s, int rate_hz,
                                         double amplitude = 0.2) {
  data::Demonstration d;
  d.task = task;
  d.commanded_time_s = time_s;
  const auto n = static_cast<Eigen::Index>(4.0 * rate_hz);
  d.Resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    d.t_s[static_cast<size_t>(i)] = t;
    const double s = std::clamp((t - 0.5) / 2.0, 0.0, 1.0);
    const double q = amplitude * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
    d.replica.q_rad.row(i) << q, 0.1, -0.2;
    d.replica.dq_radps.row(i) << 0.0, 0.0, 0.0;
    d.replica.tau_res_Nm.row(i) << 0.01 * q, 0.0, 0.0;
    d.replica.tau_ref_Nm.row(i).setZero();
    d.primary.q_rad.row(i) << q, 0.1, -0.2;
    d.primary.dq_radps.row(i) << 0.0, static_cast<double>(i), 0.0;
    d.primary.tau_res_Nm.row(i) << -0.01 * q, 0.0, 0.0;
    d.primary.tau_ref_Nm.row(i).setZero();
    d.pen_tip_m.row(i) << 0.2, 0.0, -0.07;
    d.contact_force_N.row(i).setZero();
  }
  return d;
}

inline data::Recording SyntheticRecording(int per_condition, int rate_hz = 1000) {
  data::Recording rec;
  rec.rate_hz = rate_hz;
  for (const auto& [task, time] :
       std::vector<std::pair<std::string, double>>{{"A", 3.0}, {"B", 4.0}, {"C", 2.0}})
    for (int k = 0; k < per_condition; ++k)
      rec.demos.push_back(SyntheticDemo(task, time, rate_hz, 0.2 + 0.01 * k));
  return rec;
}

}  // namespace tempo::testing_data
