#include "record/import_csv.h"

#include <Eigen/LU>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "core/sha256.h"
#include "judge/judge.h"
#include "record/recorder.h"

namespace tempo::record {

namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// Interpolates every column linearly onto t_0 + k / rate_hz (ImportCsvDemonstration's `resample`). A
// resampled row's line is the line of the sample before it.
void Resample(const std::string& file, size_t time_col, int64_t rate_hz,
              std::vector<std::vector<double>>& rows, std::vector<int>& line_of_row) {
  const double period = 1.0 / static_cast<double>(rate_hz);
  for (size_t i = 1; i < rows.size(); ++i) {
    const double dt = rows[i][time_col] - rows[i - 1][time_col];
    const std::string where = "line " + std::to_string(line_of_row[i]) + ", column t_s";
    if (!(dt > 0.0)) {
      std::ostringstream s;
      s << "time does not increase (" << rows[i - 1][time_col] << " s then " << rows[i][time_col] << " s)";
      throw DataError(file, where, s.str());
    }
    if (dt > kMaxResampleGap * period) {
      std::ostringstream s;
      s << "a gap of " << dt << " s, more than " << kMaxResampleGap
        << " sample periods, is a hole in the log, "
        << "not jitter that resampling may fill";
      throw DataError(file, where, s.str());
    }
  }
  const double t0 = rows.front()[time_col];
  const auto n = static_cast<size_t>(std::floor((rows.back()[time_col] - t0) / period + 1e-9)) + 1;
  std::vector<std::vector<double>> out(n);
  std::vector<int> lines(n);
  size_t j = 0;  // rows[j] <= t < rows[j + 1]
  for (size_t k = 0; k < n; ++k) {
    const double t = t0 + static_cast<double>(k) * period;
    while (j + 2 < rows.size() && rows[j + 1][time_col] <= t) ++j;
    const std::vector<double>&a = rows[j], &b = rows[j + 1];
    const double w = std::clamp((t - a[time_col]) / (b[time_col] - a[time_col]), 0.0, 1.0);
    out[k].resize(a.size());
    for (size_t c = 0; c < a.size(); ++c) out[k][c] = a[c] + w * (b[c] - a[c]);
    out[k][time_col] = t;
    lines[k] = line_of_row[j];
  }
  rows = std::move(out);
  line_of_row = std::move(lines);
}

std::vector<std::string> TraceColumns(const std::string& prefix, const std::string& name,
                                      const std::string& unit) {
  return {prefix + name + "1_" + unit, prefix + name + "2_" + unit, prefix + name + "3_" + unit};
}

}  // namespace

data::Demonstration ImportCsvDemonstration(const std::string& file, const std::string& task,
                                           double commanded_time_s, int64_t trial, int64_t rate_hz,
                                           const robot::RobotModel& robot, bool resample) {
  // A demonstration is seconds long, about 0.4 MB of CSV a second at 1 kHz: 1 GiB is 40 minutes.
  CheckInputFile(file, ExitCode::kBadData, "a CSV log", false, uintmax_t{1} << 30, "1 GiB");
  std::ifstream in(file);
  if (!in) throw DataError(file, "", "cannot open the CSV file: " + std::string(std::strerror(errno)));
  std::string line;
  if (!std::getline(in, line) || line.find_first_not_of(" \t\r") == std::string::npos)
    throw DataError(file, "line 1", "empty file: expected a header row of column names");
  // A spreadsheet's "CSV UTF-8" export starts with a byte order mark and may quote the names.
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  std::vector<std::string> header = SplitCsv(line);
  for (std::string& name : header)
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < header.size(); ++i) {
    if (index.count(header[i])) throw DataError(file, "line 1", "column '" + header[i] + "' appears twice");
    index[header[i]] = i;
  }
  data::Demonstration d;
  const std::vector<std::string> tip_cols{"pen_tip_x_m", "pen_tip_y_m", "pen_tip_z_m"};
  const std::vector<std::string> force_cols{"contact_force_x_N", "contact_force_y_N", "contact_force_z_N"};
  // The columns of the layout (schemas/recording.md), to point at a misspelt one.
  std::vector<std::string> layout{"t_s"};
  for (const char* robot_name : {"primary_", "replica_"})
    for (const auto& [n, u] : {std::pair<const char*, const char*>{"q", "rad"},
                               {"dq", "radps"},
                               {"tau_res", "Nm"},
                               {"tau_ref", "Nm"}})
      for (const auto& c : TraceColumns(robot_name, n, u)) layout.push_back(c);
  const size_t required = layout.size();
  layout.insert(layout.end(), tip_cols.begin(), tip_cols.end());
  layout.insert(layout.end(), force_cols.begin(), force_cols.end());
  const auto require = [&](const std::string& name) {
    if (index.count(name)) return;
    std::string others;
    for (const std::string& h : header)
      if (std::find(layout.begin(), layout.end(), h) == layout.end() && others.size() < 120)
        others += (others.empty() ? "" : ", ") + Excerpt(nlohmann::json(h));
    throw DataError(file, "line 1",
                    "missing column '" + name + "'" +
                        (others.empty() ? "" : " (columns not in the layout: " + others + ")"));
  };
  for (size_t i = 0; i < required; ++i) require(layout[i]);
  // The optional groups are all or nothing: one of them present asks for the other two.
  const auto any_of = [&](const std::vector<std::string>& cols) {
    return std::any_of(cols.begin(), cols.end(), [&](const std::string& c) { return index.count(c) > 0; });
  };
  const bool has_tip = any_of(tip_cols), has_force = any_of(force_cols);
  if (has_tip)
    for (const auto& c : tip_cols) require(c);
  if (has_force)
    for (const auto& c : force_cols) require(c);

  std::vector<std::vector<double>> rows;
  std::vector<int> line_of_row;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != header.size())
      throw DataError(
          file, "line " + std::to_string(line_no),
          "expected " + std::to_string(header.size()) + " values, got " + std::to_string(cells.size()));
    std::vector<double> row(cells.size());
    for (size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      errno = 0;
      row[i] = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || end != cells[i].c_str() + cells[i].size() || errno == ERANGE ||
          !std::isfinite(row[i]))
        throw DataError(file, "line " + std::to_string(line_no) + ", column " + header[i],
                        "expected a finite number, got " + Excerpt(cells[i]));
    }
    rows.push_back(std::move(row));
    line_of_row.push_back(line_no);
  }
  if (rows.size() < 2)
    throw DataError(file, "", "expected at least 2 samples, got " + std::to_string(rows.size()));
  if (resample) Resample(file, index["t_s"], rate_hz, rows, line_of_row);

  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  d.Resize(n);
  d.task = task;
  d.commanded_time_s = commanded_time_s;
  d.trial = trial;
  d.contact_lost_ticks = -1;  // a log has no operator's plan to lose contact against
  const auto fill = [&](data::Trace& t, const std::vector<std::string>& cols) {
    for (Eigen::Index r = 0; r < n; ++r)
      for (int j = 0; j < 3; ++j) t(r, j) = rows[static_cast<size_t>(r)][index[cols[static_cast<size_t>(j)]]];
  };
  for (Eigen::Index r = 0; r < n; ++r)
    d.t_s[static_cast<size_t>(r)] = rows[static_cast<size_t>(r)][index["t_s"]];
  fill(d.primary.q_rad, TraceColumns("primary_", "q", "rad"));
  fill(d.primary.dq_radps, TraceColumns("primary_", "dq", "radps"));
  fill(d.primary.tau_res_Nm, TraceColumns("primary_", "tau_res", "Nm"));
  fill(d.primary.tau_ref_Nm, TraceColumns("primary_", "tau_ref", "Nm"));
  fill(d.replica.q_rad, TraceColumns("replica_", "q", "rad"));
  fill(d.replica.dq_radps, TraceColumns("replica_", "dq", "radps"));
  fill(d.replica.tau_res_Nm, TraceColumns("replica_", "tau_res", "Nm"));
  fill(d.replica.tau_ref_Nm, TraceColumns("replica_", "tau_ref", "Nm"));
  for (Eigen::Index r = 0; r < n; ++r) {
    const robot::Vec3 q = d.replica.q_rad.row(r).transpose();
    if (has_tip) {
      for (int j = 0; j < 3; ++j)
        d.pen_tip_m(r, j) = rows[static_cast<size_t>(r)][index[tip_cols[static_cast<size_t>(j)]]];
    } else {
      d.pen_tip_m.row(r) = robot.TipPosition(q).transpose();
    }
    if (has_force) {
      for (int j = 0; j < 3; ++j)
        d.contact_force_N(r, j) = rows[static_cast<size_t>(r)][index[force_cols[static_cast<size_t>(j)]]];
    } else {
      // tau_res estimates minus the external torque J^T F; near singular poses the estimate is unreliable.
      const robot::Mat3 J = robot.TipJacobian(q);
      const Eigen::FullPivLU<robot::Mat3> lu(J.transpose());
      const robot::Vec3 f = lu.isInvertible()
                                ? robot::Vec3(lu.solve(-robot::Vec3(d.replica.tau_res_Nm.row(r).transpose())))
                                : robot::Vec3::Zero();
      d.contact_force_N.row(r) = f.transpose();
    }
  }
  data::CheckDemonstration(d, rate_hz, file, "", &line_of_row);
  return d;
}

data::Recording ImportCsvRecording(const ImportOptions& o, const robot::RobotModel& robot) {
  data::Recording rec;
  rec.rate_hz = o.rate_hz;
  rec.source = "import";
  rec.config_json = nlohmann::json{{"tool", "tempo-record import"}, {"task", o.task},
                                   {"time_s", o.commanded_time_s},  {"rate_hz", o.rate_hz},
                                   {"resampled", o.resample},       {"robot", o.robot_file}}
                        .dump();
  for (size_t i = 0; i < o.files.size(); ++i)
    rec.demos.push_back(ImportCsvDemonstration(o.files[i], o.task, o.commanded_time_s,
                                               static_cast<int64_t>(i), o.rate_hz, robot, o.resample));
  const std::vector<std::string> sha256 = DistinctFiles(o.files);
  for (size_t i = 0; i < o.files.size(); ++i) rec.inputs.push_back(o.files[i] + " " + sha256[i]);
  for (auto& d : rec.demos) d.measured_time_s = MeasuredTime(d, judge::JudgeConfig{});
  return rec;
}

}  // namespace tempo::record
