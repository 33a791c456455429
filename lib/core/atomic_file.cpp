#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace tempo {

namespace {
std::string ErrnoText() { return std::strerror(errno); }
}  // namespace

AtomicOutput::AtomicOutput(std::string target_path) : target_path_(std::move(target_path)) {
  if (target_path_.empty()) throw IoError("output path is empty");
  // The pid keeps two concurrent writers of the same target from sharing a temporary file.
  temp_path_ = target_path_ + ".tmp." + std::to_string(::getpid());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicOutput::Commit() {
  int fd = ::open(temp_path_.c_str(), O_RDONLY);
  if (fd < 0) throw IoError(temp_path_ + ": cannot open the temporary output to commit it: " + ErrnoText());
  ::fsync(fd);
  ::close(fd);
  if (std::rename(temp_path_.c_str(), target_path_.c_str()) != 0)
    throw IoError(target_path_ + ": cannot rename the temporary output into place: " + ErrnoText());
  committed_ = true;
}

void CheckCanCreate(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw IoError(path + ": is a directory, expected a file to write");
  const AtomicOutput probe(path);
  const int fd = ::open(probe.temp_path().c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
  if (fd < 0) throw IoError(path + ": cannot create the file: " + ErrnoText());
  ::close(fd);  // the probe's destructor removes it
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(path + ": cannot write: " + ErrnoText());
    f << text;
    f.flush();
    if (!f) throw IoError(path + ": write failed: " + ErrnoText());
  }
  out.Commit();
}

void CreateDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw IoError(path + ": cannot create the directory: " + ec.message());
}

std::string ReadTextFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(ExitCode::kBadConfig, path, "", "no such file");
  if (S_ISDIR(st.st_mode))
    throw InputError(ExitCode::kBadConfig, path, "", "is a directory, expected a file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(ExitCode::kBadConfig, path, "", "cannot read: " + ErrnoText());
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace tempo
