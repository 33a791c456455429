#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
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

// This machine's name, in the temporary files' names, so that a writer removes only the leftovers of dead
// processes of its own machine (a folder may be shared by several, over NFS).
const std::string& HostName() {
  static const std::string name = [] {
    char buf[256] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return std::string("host");
    std::string n(buf);
    for (char& ch : n)
      if (ch == '/' || ch == '.') ch = '_';
    return n;
  }();
  return name;
}

// Removes `target`'s temporary files left by writers on this machine that died before committing (a
// SIGKILL, a power cut): <target>.tmp.<host>.<pid> whose process is gone. Best effort, errors ignored.
void RemoveStaleTemporaries(const std::string& target) {
  namespace fs = std::filesystem;
  const fs::path t(target);
  const std::string prefix = t.filename().string() + ".tmp." + HostName() + ".";
  std::error_code ec;
  fs::directory_iterator it(t.has_parent_path() ? t.parent_path() : fs::path("."), ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.size() > prefix.size() + 9 || name.rfind(prefix, 0) != 0)
      continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to know
    std::error_code ignored;
    fs::remove(it->path(), ignored);
  }
}
}  // namespace

AtomicOutput::AtomicOutput(std::string target_path) : target_path_(std::move(target_path)) {
  if (target_path_.empty()) throw IoError("output path is empty");
  RemoveStaleTemporaries(target_path_);
  // The pid keeps two concurrent writers of the same target from sharing a temporary file.
  temp_path_ = target_path_ + ".tmp." + HostName() + "." + std::to_string(::getpid());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicOutput::Commit() {
  int fd = ::open(temp_path_.c_str(), O_RDONLY);
  if (fd < 0) throw IoError(temp_path_ + ": cannot open the temporary output to commit it: " + ErrnoText());
  // A full disk or a failed write-back can show only here (NFS, quotas, delayed allocation): such a file is
  // not renamed into place.
  const bool synced = ::fsync(fd) == 0;
  const std::string sync_error = synced ? "" : ErrnoText();
  if (::close(fd) != 0 || !synced)
    throw IoError(target_path_ + ": cannot write: " + (synced ? ErrnoText() : sync_error));
  if (std::rename(temp_path_.c_str(), target_path_.c_str()) != 0)
    throw IoError(target_path_ + ": cannot rename the temporary output into place: " + ErrnoText());
  committed_ = true;
}

namespace {

// Creates and removes the temporary file a writer of `path` would use: 0, or the errno of the failed create
// (taken before the probe's clean-up can change errno).
int CreateTemporaryOf(const std::string& path) {
  const AtomicOutput probe(path);
  const int fd = ::open(probe.temp_path().c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
  if (fd < 0) return errno;
  ::close(fd);  // the probe's destructor removes it
  return 0;
}

}  // namespace

void CheckCanCreate(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw IoError(path + ": is a directory, expected a file to write");
  if (const int error = CreateTemporaryOf(path))
    throw IoError(path + ": cannot create the file: " + std::strerror(error));
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(path + ": cannot write: " + ErrnoText());
    f << text;
    f.close();
    if (!f) throw IoError(path + ": write failed: " + ErrnoText());
  }
  out.Commit();
}

void CopyFileAtomically(const std::string& from, const std::string& to) {
  AtomicOutput out(to);
  std::error_code ec;
  std::filesystem::copy_file(from, out.temp_path(), std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw IoError(to + ": cannot copy " + from + " there: " + ec.message());
  out.Commit();
}

void CopyTreeAtomically(const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  CreateDirectories(to);
  std::error_code ec;
  for (fs::recursive_directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string target = (fs::path(to) / fs::relative(it->path(), from)).string();
    std::error_code kind_ec;
    if (it->is_directory(kind_ec))
      CreateDirectories(target);
    else
      CopyFileAtomically(it->path().string(), target);
  }
  if (ec) throw IoError(from + ": cannot read the directory: " + ec.message());
}

void CreateDirectories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw IoError(path + ": cannot create the directory: " + ec.message());
}

void CheckCanCreateDirectory(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path existing = fs::absolute(path, ec);
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw IoError(path + ": cannot create the directory: " + existing.string() + " is not a directory");
  // A probe file where the directory would be made; the error names the directory the user gave.
  if (const int error = CreateTemporaryOf((existing / ".tempo-probe").string()))
    throw IoError(path + ": cannot create the directory: " + std::strerror(error));
}

void CheckOutputIsNoInput(const std::string& output_option, const std::string& output,
                          const std::vector<std::pair<std::string, std::string>>& inputs) {
  struct stat out {};
  if (output.empty() || ::stat(output.c_str(), &out) != 0) return;  // a new file is no input
  for (const auto& [option, input] : inputs) {
    struct stat in {};
    if (::stat(input.c_str(), &in) == 0 && in.st_dev == out.st_dev && in.st_ino == out.st_ino)
      throw Error(ExitCode::kUsage, output_option + " " + output + " is the input " + option + " " + input +
                                        ": an output never replaces an input; write it elsewhere");
  }
}

void CheckOutputsAreNoInputs(const std::string& output_option, const std::string& dir,
                             const std::vector<std::string>& names,
                             const std::vector<std::pair<std::string, std::string>>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return;  // a new folder holds no input
  for (const std::string& name : names) {
    const std::string path = (fs::path(dir) / name).string();
    if (name.empty() || name.back() != '/') {
      CheckOutputIsNoInput(output_option + " " + dir + ":", path, inputs);
      continue;
    }
    const fs::path folder = fs::weakly_canonical(path, ec);
    if (ec) continue;
    for (const auto& [option, input] : inputs) {
      const fs::path in = fs::weakly_canonical(input, ec);
      if (ec) continue;
      const auto [end, unused] = std::mismatch(folder.begin(), folder.end(), in.begin(), in.end());
      if (end == folder.end())
        throw Error(ExitCode::kUsage, output_option + " " + dir + ": " + path +
                                          " is a folder it rewrites, and it holds the input " + option + " " +
                                          input + ": an output never replaces an input; write it elsewhere");
    }
  }
}

void CheckInputFile(const std::string& path, ExitCode code, const std::string& kind, bool nonempty,
                    uintmax_t max_bytes, const std::string& limit_text) {
  // As the caller's readers throw: a data file's fault is a DataError, a config's a ConfigError.
  const auto fail = [&](const std::string& what) {
    if (code == ExitCode::kBadData) throw DataError(path, "", what);
    if (code == ExitCode::kBadConfig) throw ConfigError(path, "", what);
    throw InputError(code, path, "", what);
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    fail(errno == ENOENT || errno == ENOTDIR ? "no such file" : "cannot read: " + ErrnoText());
  if (S_ISDIR(st.st_mode)) fail("is a directory, expected " + kind);
  if (!S_ISREG(st.st_mode)) fail("is not a regular file, expected " + kind);
  if (nonempty && st.st_size == 0) fail("empty file, expected " + kind);
  if (max_bytes > 0 && static_cast<uintmax_t>(st.st_size) > max_bytes)
    fail("is " + std::to_string(st.st_size) + " bytes, more than the " + limit_text + " " + kind +
         " may have");
}

std::string ReadTextFile(const std::string& path) {
  CheckInputFile(path, ExitCode::kBadConfig, "a JSON file", false, uintmax_t{64} << 20, "64 MiB");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(ExitCode::kBadConfig, path, "", "cannot read: " + ErrnoText());
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace tempo
