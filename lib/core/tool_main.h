// The frame of every tempo executable: parse the command line with CLI11, run the body, turn errors into
// one clear line on stderr and a documented exit code (core/error.h, docs/reference.md "Exit codes").
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace tempo {

// `configure` adds options to the app; `body` runs after a successful parse and returns an exit code.
// --help and --version are handled here. Never throws.
int ToolMain(int argc, char** argv, const std::string& name, const std::string& description,
             const std::function<void(CLI::App&)>& configure, const std::function<int()>& body);

}  // namespace tempo
