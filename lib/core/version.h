// What made an output: tempo's version and where its default data (parameter files, templates) live.
#pragma once

#include <string>

namespace tempo {

// e.g. "tempo 0.1.0"
std::string ToolVersion();
// The data/ folder of the source tree, overridable by the TEMPO_DATA_DIR environment variable.
std::string DataDir();
// `relative` resolved against DataDir() unless it is absolute or exists relative to the working directory.
std::string ResolveDataPath(const std::string& relative);

}  // namespace tempo
