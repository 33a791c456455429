#include "record/import_csv.h"

#include <Eigen/LU>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/json_reader.h"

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

std::vector<std::string> TraceColumns(const std::string& prefix, const std::string& name,
                                      const std::string& unit) {
  return {prefix + name + "1_" + unit, prefix + name + "2_" + unit, prefix + name + "3_" + unit};
}

}  // namespace

data::Demonstration ImportCsvDemonstration(const std::string& file, const std::string& task,
                                           double commanded_time_s, int64_t trial, int64_t rate_hz,
                                           const robot::RobotModel& robot) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw DataError(file, "", "no such file");
  if (std::filesystem::is_directory(file, ec)) throw DataError(file, "", "is a directory, expected a CSV file");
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
  }
  if (rows.size() < 2)
    throw DataError(file, "", "expected at least 2 samples, got " + std::to_string(rows.size()));

  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  d.Resize(n);
  d.task = task;
  d.commanded_time_s = commanded_time_s;
  d.trial = trial;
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
  data::CheckDemonstration(d, rate_hz, file, "");
  return d;
}

}  // namespace tempo::record
