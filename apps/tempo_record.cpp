// tempo-record: simulated bilateral teleoperation. The operator writes the letters of the config's grid at
// their commanded completion times; both robots are logged at 1 kHz into one recording
// (schemas/recording.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/atomic_file.h"
#include "core/cli_checks.h"
#include "core/progress.h"
#include "core/sha256.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "record/import_csv.h"
#include "record/recorder.h"
#include "sim/sim_config.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/record.json", out;
  bool quiet = false;
  CLI::App* import = nullptr;
  std::string import_task, robot_file = tempo::DataDir() + "/robots/touch.json";
  double import_time = 0.0;
  int import_rate = 1000;
  bool import_resample = false;
  std::vector<std::string> csv_files;
  return tempo::ToolMain(
      argc, argv, "tempo-record",
      "Records demonstrations by simulated bilateral teleoperation of the Touch pair (default: the paper's "
      "90, "
      "A at 3/6/9 s, B at 4/7/10 s, C at 2/5/8 s, ten each) into one HDF5 recording. Progress on stderr, a "
      "JSON "
      "summary on stdout.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "record config (schemas/record.schema.json)")
            ->capture_default_str();
        app.add_option("--out", out, "output recording (HDF5); required");
        app.add_flag("--quiet", quiet, "no progress on stderr");
        import = app.add_subcommand(
            "import",
            "Converts a real device's 1 kHz CSV logs (one file per demonstration, layout in "
            "schemas/recording.md) into a recording; checks time, rate and values.");
        import->add_option("--task", import_task, "task of every file")
            ->required()
            ->check(CLI::IsMember({"A", "B", "C"}));
        import->add_option("--time", import_time, "commanded completion time of every file, s")
            ->required()
            ->check(tempo::FiniteRange(0.1, 60.0));
        import->add_option("--rate", import_rate, "the logs' sample rate, Hz")
            ->capture_default_str()
            ->check(CLI::Range(100, 100000));
        import
            ->add_option("--robot", robot_file,
                         "robot parameters, for the pen tip and contact force when the logs lack them (a "
                         "relative path: the working directory, then data/)")
            ->capture_default_str();
        import->add_flag(
            "--resample", import_resample,
            "interpolate each log onto a uniform grid at --rate (for logs whose sample times jitter; "
            "gaps of more than 10 periods are still refused)");
        import->add_option("--out", out, "output recording (HDF5)")->required();
        import->add_option("files", csv_files, "CSV files, one per demonstration")->required();
        import->callback([&app] {
          if (app.count("--config") > 0)
            throw CLI::ValidationError("--config", "is the simulated recording's; import takes no config");
      });
},
      [&] {
  if (out.empty()) {
    std::cerr << "tempo-record: --out is required (see tempo-record --help)\n";
    return static_cast<int>(tempo::ExitCode::kUsage);
  }
  if (import->parsed()) {
    std::vector<std::pair<std::string, std::string>> inputs_named{
        {"--robot", tempo::ResolveDataPath(robot_file)}};
    for (const std::string& f : csv_files) inputs_named.push_back({"files", f});
    tempo::CheckOutputIsNoInput("--out", out, inputs_named);
    const tempo::robot::RobotModel robot(
        tempo::robot::LoadRobotParameters(tempo::ResolveDataPath(robot_file)));
    tempo::CheckCanCreate(out);  // now, not after reading every log
    const tempo::data::Recording rec = tempo::record::ImportCsvRecording(
        {csv_files, import_task, import_time, import_rate, import_resample, robot_file}, robot);
    tempo::data::WriteRecording(out, rec);
    std::cout
        << nlohmann::json{{"out", out}, {"demonstrations", rec.demos.size()}, {"source", "import"}}.dump(2)
        << "\n";
    return 0;
  }
  tempo::CheckOutputIsNoInput("--out", out, {{"--config", config_file}});
  const tempo::record::RecordConfig config = tempo::record::LoadRecordConfig(config_file);
  tempo::CheckCanCreate(out);  // now, not after the whole grid
  const size_t total = tempo::record::ExpandGrid(config).size();
  tempo::Progress progress("tempo-record", static_cast<long>(total), quiet);
  tempo::data::Recording rec =
      tempo::record::RecordGrid(config, [&](size_t i, const tempo::data::Demonstration& d) {
        progress.Update(static_cast<long>(i + 1),
                        d.task + " " + std::to_string(d.commanded_time_s).substr(0, 4) + " s");
      });
  progress.Finish(static_cast<long>(total));
  rec.config_json = nlohmann::json{{"tool", "tempo-record"},
                                   {"config_file", config_file},
                                   {"config", tempo::record::RecordConfigToJson(config)}}
                        .dump();
  rec.inputs = {tempo::HashedInput(config_file)};
  tempo::data::WriteRecording(out, rec);
  // Summary: per condition, the measured completion time against the command, the QA counters and how
  // many demonstrations the letter judge passes.
  const nlohmann::json conditions = tempo::record::ConditionSummary(rec, tempo::judge::Judge(config.judge));
  std::cout << nlohmann::json{{"out", out}, {"demonstrations", rec.demos.size()}, {"conditions", conditions}}
                   .dump(2)
            << "\n";
  return 0;
      });
}
