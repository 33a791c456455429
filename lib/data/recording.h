// The recording layout (schemas/recording.md): 1 kHz logs of both robots under bilateral control, one
// group per demonstration, self-describing through attributes. Written by tempo-record (simulated or
// imported from a real device) and tempo-run (a rollout), read by tempo-prepare and the judge.
//
//   /                      tempo_kind = "recording", tempo_schema_version, tempo_version, rate_hz,
//                          joint_names, source, config (JSON text), inputs (file hashes)
//   /data/demo_N/          task, commanded_time_s, measured_time_s, trial, seed, saturation_ticks,
//                          contact_lost_ticks
//     t_s          [N]     true time of each sample, s
//     primary/     q_rad, dq_radps, tau_res_Nm, tau_ref_Nm       [N, 3]
//     replica/     q_rad, dq_radps, tau_res_Nm, tau_ref_Nm       [N, 3]
//                  pen_tip_m, contact_force_N                    [N, 3]
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace tempo::data {

constexpr const char* kRecordingKind = "recording";
constexpr int64_t kRecordingSchemaVersion = 1;

using Trace = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct RobotTrace {
  Trace q_rad, dq_radps, tau_res_Nm, tau_ref_Nm;
  void Resize(Eigen::Index n);
  void KeepFirst(Eigen::Index n);  // the first n rows, the rest dropped
};

struct Demonstration {
  std::string task;
  double commanded_time_s = 0.0;
  double measured_time_s = 0.0;
  int64_t trial = 0;
  int64_t seed = 0;
  std::vector<double> t_s;
  RobotTrace primary, replica;
  Trace pen_tip_m, contact_force_N;
  int64_t saturation_ticks = 0;
  int64_t contact_lost_ticks = 0;
  // Its group under /data in the file it was read from (a recording written by tempo names them demo_0,
  // demo_1, ...); empty for one not read from a file. Not written: the writer numbers the groups.
  std::string group;

  Eigen::Index size() const { return static_cast<Eigen::Index>(t_s.size()); }
  void Resize(Eigen::Index n);     // n rows, their values unset
  void KeepFirst(Eigen::Index n);  // the first n rows, the rest dropped (a rollout ended early)
};

struct Recording {
  int64_t rate_hz = 1000;
  std::string source = "simulation";  // or "import", "rollout"
  std::string config_json = "{}";     // what made it
  std::vector<std::string> inputs;    // "path sha256" of the input files
  std::vector<Demonstration> demos;
};

// Writes atomically (temporary file, then rename). Throws IoError.
void WriteRecording(const std::string& path, const Recording& recording);

// Reads and checks a recording: kind and schema version, every dataset present with matching lengths and
// 3 columns, time strictly increasing at the stated rate (within 1 %), no NaN or infinite value.
// Throws DataError naming the file, the dataset and what was wrong.
Recording ReadRecording(const std::string& path);

// Checks one demonstration's consistency (used by the reader and by importers). Throws DataError. An
// importer passes the text file's line of each sample, so that a time error names the line, not the row.
void CheckDemonstration(const Demonstration& d, int64_t rate_hz, const std::string& file,
                        const std::string& group, const std::vector<int>* line_of_row = nullptr);

}  // namespace tempo::data
