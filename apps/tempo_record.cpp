// tempo-record: simulated bilateral teleoperation. The operator writes the letters of the config's grid at
// their commanded completion times; both robots are logged at 1 kHz into one recording
// (schemas/recording.md).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/cli_checks.h"
#include "core/error.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "record/stages.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/record.json", out;
  bool quiet = false;
  CLI::App* importing = nullptr;
  std::string import_task, robot_file = tempo::DataDir() + "/robots/touch.json";
  double import_time = 0.0;
  int import_rate = 1000;
  bool import_resample = false;
  std::vector<std::string> csv_files;
  return tempo::ToolMain(
      argc, argv, "tempo-record",
      "Records demonstrations by simulated bilateral teleoperation of the Touch pair (default: the paper's "
      "90, A at 3/6/9 s, B at 4/7/10 s, C at 2/5/8 s, ten each) into one HDF5 recording. Progress on "
      "stderr, a JSON summary on stdout.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "record config (schemas/record.schema.json)")
            ->capture_default_str();
        app.add_option("--out", out, "output recording (HDF5); required");
        app.add_flag("--quiet", quiet, "no progress on stderr");
        importing = app.add_subcommand(
            "import",
            "Converts a real device's 1 kHz CSV logs (one file per demonstration, layout in "
            "schemas/recording.md) into a recording; checks time, rate and values.");
        importing->add_option("--task", import_task, "task of every file")
            ->required()
            ->check(CLI::IsMember({"A", "B", "C"}));
        importing->add_option("--time", import_time, "commanded completion time of every file, s")
            ->required()
            ->check(tempo::FiniteRange(0.1, 60.0));
        importing->add_option("--rate", import_rate, "the logs' sample rate, Hz")
            ->capture_default_str()
            ->check(CLI::Range(100, 100000));
        importing
            ->add_option("--robot", robot_file,
                         "robot parameters, for the pen tip and contact force when the logs lack them (a "
                         "relative path: the working directory, then data/)")
            ->capture_default_str();
        importing->add_flag(
            "--resample", import_resample,
            "interpolate each log onto a uniform grid at --rate (for logs whose sample times jitter; "
            "gaps of more than 10 periods are still refused)");
        importing->add_option("--out", out, "output recording (HDF5)")->required();
        importing->add_option("files", csv_files, "CSV files, one per demonstration")->required();
        importing->callback([&app] {
          if (app.count("--config") > 0)
            throw CLI::ValidationError("--config", "is the simulated recording's; import takes no config");
        });
      },
      [&] {
        if (out.empty()) {
          std::cerr << "tempo-record: --out is required (see tempo-record --help)\n";
          return static_cast<int>(tempo::ExitCode::kUsage);
        }
        const nlohmann::json summary =
            importing->parsed()
                ? tempo::record::RunImportStage(
                      {{csv_files, import_task, import_time, import_rate, import_resample, robot_file}, out})
                : tempo::record::RunRecordStage({config_file, out, quiet});
        std::cout << summary.dump(2) << "\n";
        return 0;
      });
}
