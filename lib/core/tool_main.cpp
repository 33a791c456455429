#include "core/tool_main.h"

#include <malloc.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "core/error.h"
#include "core/version.h"

namespace tempo {

namespace {

// The tools allocate the same large buffers over and over (a rollout's 1 kHz log, a training iteration's
// activations). glibc would map each above 128 kB to 32 MB afresh and unmap it when freed, and return freed
// heap to the system, so that every run page-faults its buffers in again (a third of a training iteration,
// a fifth of an evaluation grid, measured). Here nothing is mapped apart and freed memory stays with the
// process, to be used again.
void KeepFreedMemory() {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace

int ToolMain(int argc, char** argv, const std::string& name, const std::string& description,
             const std::function<void(CLI::App&)>& configure, const std::function<int()>& body) {
  KeepFreedMemory();
  CLI::App app(description, name);
  app.set_version_flag("--version", ToolVersion());
  try {
    configure(app);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << " (see " << name << " --help)\n";
    return static_cast<int>(ExitCode::kUsage);
  }
  try {
    return body();
  } catch (const Error& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return static_cast<int>(e.code());
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the system refuses (too long, a folder that may not be entered) where the tools look for or
    // make their outputs.
    std::cerr << name << ": error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return static_cast<int>(ExitCode::kIo);
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": error: out of memory\n";
    return static_cast<int>(ExitCode::kRuntimeFault);
  } catch (const std::exception& e) {
    std::cerr << name << ": internal error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kRuntimeFault);
  }
}

}  // namespace tempo
