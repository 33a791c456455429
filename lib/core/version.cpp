#include "core/version.h"

#include <sys/stat.h>

#include <cstdlib>

namespace tempo {

std::string ToolVersion() { return std::string("tempo ") + TEMPO_VERSION; }

std::string DataDir() {
  if (const char* env = std::getenv("TEMPO_DATA_DIR"); env && *env) return env;
  return TEMPO_DATA_DIR;
}

std::string ResolveDataPath(const std::string& relative) {
  if (relative.empty() || relative.front() == '/') return relative;
  struct stat st {};
  if (::stat(relative.c_str(), &st) == 0) return relative;
  return DataDir() + "/" + relative;
}

}  // namespace tempo
