// SHA-256 of bytes and files, so that every output records the exact inputs that made it.
#pragma once

#include <string>

namespace tempo {

std::string Sha256Hex(const std::string& bytes);
// Throws InputError (ExitCode::kBadData) when the file cannot be read.
std::string Sha256OfFile(const std::string& path);

}  // namespace tempo
