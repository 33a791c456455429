// Atomic outputs: write to a temporary file beside the target, then rename over it, so that a run killed at
// any moment leaves either the previous file or none at the target path, never a partial one.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace tempo {

// A temporary path in the target's directory (same file system, so that rename is atomic):
// <target>.tmp.<host>.<pid>. The destructor removes the temporary file unless Commit() renamed it into
// place; the constructor removes those of the same target that dead processes of this machine left.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::string target_path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& temp_path() const { return temp_path_; }
  const std::string& target_path() const { return target_path_; }
  // fsyncs the temporary file and renames it to the target. Throws IoError.
  void Commit();

 private:
  std::string target_path_;
  std::string temp_path_;
  bool committed_ = false;
};

// Checks, before long work, that an output can be created at `path`: creates and removes the temporary file
// the writer would use. Throws IoError naming `path` (exit code 5) if it is a directory or its directory
// is missing, not a directory or not writable.
void CheckCanCreate(const std::string& path);

// Refuses an output file that is one of the inputs, before any work: the same file (device and inode) by any
// path, a symlink, ".." or a hard link. `inputs` are {option, path} as the command line named them (an
// input that does not exist is left to its reader). Throws Error(kUsage, exit 2) naming both.
void CheckOutputIsNoInput(const std::string& output_option, const std::string& output,
                          const std::vector<std::pair<std::string, std::string>>& inputs);

// The same for an output folder: each file the tool writes there (`names`, relative to `dir`) checked as
// above; a name ending in '/' is a folder the tool fills, and any input inside it is refused as well.
void CheckOutputsAreNoInputs(const std::string& output_option, const std::string& dir,
                             const std::vector<std::string>& names,
                             const std::vector<std::pair<std::string, std::string>>& inputs);

// Checks that an input may be opened and read to its end: it exists, is a regular file (a pipe would block
// and a device such as /dev/zero never end), holds at least one byte where `nonempty`, and at most
// `max_bytes` (0: no limit; `limit_text` says it, e.g. "64 MiB"). `kind` names what was expected ("a JSON
// file"). Throws InputError(code) naming the file: "no such file", "is a directory, expected <kind>", ...
void CheckInputFile(const std::string& path, ExitCode code, const std::string& kind, bool nonempty,
                    uintmax_t max_bytes = 0, const std::string& limit_text = "");

// Writes `text` to `path` atomically. Throws IoError.
void WriteTextFileAtomically(const std::string& path, const std::string& text);

// Copies the file `from` to `to` atomically (a previous `to` is replaced). Throws IoError naming the file.
void CopyFileAtomically(const std::string& from, const std::string& to);

// Copies the tree under `from` into `to`, creating directories and copying each file atomically. Throws
// IoError naming the file or directory.
void CopyTreeAtomically(const std::string& from, const std::string& to);

// Creates a directory and its missing parents (an existing one is fine). Throws IoError naming `path`, e.g.
// when a part of it is a regular file.
void CreateDirectories(const std::string& path);

// Throws IoError now when `path` could not later be made a directory to write files in: a file is in its
// way, or a file cannot be created in it or in its nearest existing parent. Creates nothing.
void CheckCanCreateDirectory(const std::string& path);

// Reads a whole text file. Throws InputError (exit 3) if it is missing, a directory, not a regular file, over
// 64 MiB or unreadable.
std::string ReadTextFile(const std::string& path);

}  // namespace tempo
