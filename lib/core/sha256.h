// SHA-256 of bytes and files, so that every output records the exact inputs that made it.
#pragma once

#include <string>
#include <vector>

namespace tempo {

std::string Sha256Hex(const std::string& bytes);
// Throws InputError (ExitCode::kBadData) when the file cannot be read.
std::string Sha256OfFile(const std::string& path);

// An output's record of one input, "<name> <sha256>" (the `inputs` attribute of recordings, datasets and
// models): the file as named, hashed where it is read (`path`, by default the name itself; e.g. a data file
// named relative to data/ and read through ResolveDataPath).
std::string HashedInput(const std::string& name, const std::string& path = "");

// The SHA-256 of each file, in order. Throws DataError naming the later of two files with the same bytes
// (one input given twice, under another name or as a copy).
std::vector<std::string> DistinctFiles(const std::vector<std::string>& paths);

}  // namespace tempo
