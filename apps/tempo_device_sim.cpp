// tempo-device-sim: serves the simulator's Touch over tempo's UDP device protocol (control/device_packet.h),
// as a lab's device process serves its robot: a run config's "device" {"udp": "HOST:PORT"} reaches it
// (lib/sim/device_server.h). For tests and benchmarks of the UDP transport, and as the reference server.
#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/stop_signal.h"
#include "core/tool_main.h"
#include "device/server.h"

int main(int argc, char** argv) {
  tempo::device::DeviceServerOptions options;
  std::string port_file;
  int64_t kill_after_ticks = -1;
  return tempo::ToolMain(
      argc, argv, "tempo-device-sim",
      "Serves the simulated Touch over tempo's UDP device protocol (docs/devices.md, \"UDP\"): one simulated "
      "device per client, opened from what the client's tempo-run sends. Prints {\"listening\": HOST:PORT} "
      "on "
      "stdout, serves until SIGINT or SIGTERM, then prints what it served.",
      [&](CLI::App& app) {
        app.add_option("--host", options.host, "address to listen on")->capture_default_str();
        app.add_option("--port", options.port, "UDP port (0: a free one, printed)")
            ->capture_default_str()
            ->check(CLI::Range(0, 65535));
        app.add_option("--port-file", port_file, "also write the port to this file (written atomically)");
        app.add_option("--drop-every", options.drop_every,
                       "test hook: leave every N-th answer to a tick unsent (0: none)")
            ->capture_default_str()
            ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
        app.add_option("--kill-after-ticks", kill_after_ticks,
                       "test hook: after N ticks the process kills itself (SIGKILL) at the next, as a crash "
                       "or a pulled cable would end it")
            ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
      },
      [&] {
        options.silent_after_ticks = kill_after_ticks;
        tempo::device::DeviceServer server(options);
        const std::string address = options.host + ":" + std::to_string(server.port());
        if (!port_file.empty())
          tempo::WriteTextFileAtomically(port_file, std::to_string(server.port()) + "\n");
        std::cout << nlohmann::json{{"listening", address}}.dump() << std::endl;
        const tempo::StopSignals stop_signals;
        if (server.Serve([] { return tempo::StopRequested(); })) std::raise(SIGKILL);
        const tempo::device::DeviceServerStats& s = server.stats();
        std::cout << nlohmann::json{{"sessions", s.sessions},        {"ticks", s.ticks},
                                    {"repeats", s.repeats},          {"dropped", s.dropped},
                                    {"refused", s.refused},          {"malformed", s.malformed},
                                    {"open", server.open_sessions()}}
                         .dump()
                  << std::endl;
        return 0;
      });
}
