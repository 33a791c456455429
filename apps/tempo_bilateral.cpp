// tempo-bilateral: checks the simulated pair's bilateral control on a scripted press-and-stroke motion
// (a hand moves the primary in free air, onto the paper, along a stroke and up) and reports tracking and
// force errors. Use it to choose gains and cut-offs before recording demonstrations.
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/atomic_file.h"
#include "core/cli_checks.h"
#include "core/tool_main.h"
#include "core/version.h"
#include "sim/pair_log.h"
#include "sim/scenarios.h"

int main(int argc, char** argv) {
  std::string config_file = tempo::DataDir() + "/configs/sim.json", out;
  double hand_k = 200.0, hand_b = 4.0;
  return tempo::ToolMain(
      argc, argv, "tempo-bilateral",
      "Runs the scripted press-and-stroke motion on the simulated Touch pair under four-channel bilateral "
      "control and prints tracking and force-sum errors as JSON.",
      [&](CLI::App& app) {
        app.add_option("--config", config_file, "simulator config (schemas/sim.schema.json)")
            ->capture_default_str();
        app.add_option("--out", out, "write the 1 kHz log in the recording layout (HDF5)");
        app.add_option("--hand-stiffness", hand_k, "hand impedance, N/m")
            ->capture_default_str()
            ->check(tempo::FiniteRange(1.0, 1e5));
        app.add_option("--hand-damping", hand_b, "hand damping, N s/m")
            ->capture_default_str()
            ->check(tempo::FiniteRange(0.0, 1e3));
      },
      [&] {
        tempo::CheckOutputIsNoInput("--out", out, {{"--config", config_file}});
        const tempo::sim::SimConfig config = tempo::sim::LoadSimConfig(config_file);
        const tempo::robot::RobotModel truth(tempo::sim::LoadRobotOf(config));
        std::vector<tempo::sim::PairSample> samples;
        const auto m =
            tempo::sim::RunPressAndStroke(truth, config, {hand_k, hand_b}, out.empty() ? nullptr : &samples);
        const nlohmann::json summary = {
            {"tracking_rms_free_mrad", m.tracking_rms_free_rad * 1e3},
            {"tracking_rms_contact_mrad", m.tracking_rms_contact_rad * 1e3},
            {"force_sum_rms_free_mNm", m.force_sum_rms_free_Nm * 1e3},
            {"force_sum_rms_contact_mNm", m.force_sum_rms_contact_Nm * 1e3},
            {"replica_torque_rms_contact_mNm", m.replica_torque_rms_contact_Nm * 1e3},
            {"mirror_correlation", m.mirror_correlation},
            {"contact_force_mean_N", m.contact_force_mean_N},
            {"contact_fraction", m.contact_fraction},
            {"saturated_ticks", m.saturated_ticks}};
        if (!out.empty()) {
          tempo::data::Recording rec;
          rec.rate_hz = config.rates.control_hz;
          rec.source = "simulation";
          rec.config_json = nlohmann::json{{"tool", "tempo-bilateral"},
                                           {"sim", tempo::sim::SimConfigToJson(config)},
                                           {"hand", {{"stiffness_Npm", hand_k}, {"damping_Nspm", hand_b}}}}
                                .dump();
          tempo::data::Demonstration d = tempo::sim::DemonstrationFromSamples(samples);
          d.task = "press-and-stroke";
          d.commanded_time_s = samples.back().t_s;
          d.measured_time_s = samples.back().t_s;
          rec.demos.push_back(std::move(d));
          tempo::data::WriteRecording(out, rec);
        }
        std::cout << summary.dump(2) << "\n";
        return 0;
      });
}
