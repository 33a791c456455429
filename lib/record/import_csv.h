// Import of a real device's 1 kHz logs: one CSV file per demonstration, converted into the recording
// layout so that everything downstream accepts it unchanged. The layout (schemas/recording.md, "CSV
// import"): a header row naming the columns, then one row per sample, comma-separated, in any order of
// columns:
//   t_s,
//   primary_q{1,2,3}_rad, primary_dq{1,2,3}_radps, primary_tau_res{1,2,3}_Nm, primary_tau_ref{1,2,3}_Nm,
//   replica_q{1,2,3}_rad, replica_dq{1,2,3}_radps, replica_tau_res{1,2,3}_Nm, replica_tau_ref{1,2,3}_Nm,
// and optionally pen_tip_{x,y,z}_m and contact_force_{x,y,z}_N. Without the pen tip it is computed from
// the replica's angles by forward kinematics; without the contact force it is estimated from the replica's
// reaction torque, F = -J^-T tau_res (a real Touch has no force sensor).
#pragma once

#include <string>
#include <vector>

#include "data/recording.h"
#include "robot/touch_model.h"

namespace tempo::record {

// A log whose sample times jitter or drop samples (a PC clock, a logger that misses a tick): with
// `resample`, every column is interpolated linearly onto the uniform grid t_0 + k / rate_hz. Time must
// still strictly increase, and a gap of more than kMaxResampleGap periods is refused (that is a hole in the
// data, not jitter).
constexpr int kMaxResampleGap = 10;

// Reads one CSV file. Checks that every required column is there, every value parses and is finite, time
// strictly increases, and (unless resampled) the sample period matches rate_hz within 1 %. Throws DataError
// naming the file, the line and column, and what was wrong.
data::Demonstration ImportCsvDemonstration(const std::string& file, const std::string& task,
                                           double commanded_time_s, int64_t trial, int64_t rate_hz,
                                           const robot::RobotModel& robot, bool resample = false);

// What `tempo-record import` converts: one task and command for every file.
struct ImportOptions {
  std::vector<std::string> files;  // one CSV log per demonstration
  std::string task;
  double commanded_time_s = 0.0;
  int rate_hz = 1000;
  bool resample = false;
  std::string robot_file;  // as the user named it, for the provenance (`robot` is its model)
};

// The logs as one recording: every file imported (ImportCsvDemonstration), what made it (the options, each
// file's sha256; a file given twice is refused: it would be two demonstrations), and each demonstration's
// measured completion time under the judge's default thresholds (-1 without a stroke).
data::Recording ImportCsvRecording(const ImportOptions& options, const robot::RobotModel& robot);

}  // namespace tempo::record
