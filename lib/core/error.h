// Errors of tempo, in three kinds (STYLE.md, habit 7):
//  - programmer invariants are `assert`s;
//  - bad input (a config, a data file, a command line) is an InputError carrying the file, the field
//    (a JSON path or an HDF5 path) and what was found;
//  - a run-time failure (a controller fault, a non-finite state) is a RuntimeFault.
// Each kind maps to one documented process exit code, so that batch jobs can tell them apart.
#pragma once

#include <stdexcept>
#include <string>

namespace tempo {

// Process exit codes, documented in docs/reference.md ("Exit codes").
enum class ExitCode : int {
  kOk = 0,
  kRuntimeFault = 1,   // a run failed while running (non-finite state, controller fault)
  kUsage = 2,          // bad command line (CLI11 parse errors)
  kBadConfig = 3,      // a JSON config is missing, malformed or out of range
  kBadData = 4,        // an input data file (HDF5, CSV) is missing, of the wrong kind or inconsistent
  kIo = 5,             // an output could not be written
  kInterrupted = 130,  // stopped by SIGINT or SIGTERM after saving what it needs to resume
};

class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

// Bad input. The message reads "<file>: <field>: <what>" so that one line says where and what.
class InputError : public Error {
 public:
  InputError(ExitCode code, std::string file, std::string field, const std::string& what)
      : Error(code, Compose(file, field, what)),
        file_(std::move(file)),
        field_(std::move(field)),
        reason_(what) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  // What is wrong, without the file and the field (the message's last part).
  const std::string& reason() const { return reason_; }

  // The same error, its message followed by `context` (e.g. which config named the file).
  InputError(const InputError& e, const std::string& context)
      : Error(e.code(), std::string(e.what()) + context),
        file_(e.file_),
        field_(e.field_),
        reason_(e.reason_ + context) {}

 private:
  static std::string Compose(const std::string& file, const std::string& field, const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (!field.empty()) s += ": " + field;
    return s + ": " + what;
  }
  std::string file_;
  std::string field_;
  std::string reason_;
};

class ConfigError : public InputError {
 public:
  ConfigError(std::string file, std::string json_path, const std::string& what)
      : InputError(ExitCode::kBadConfig, std::move(file), std::move(json_path), what) {}
};

class DataError : public InputError {
 public:
  DataError(std::string file, std::string object_path, const std::string& what)
      : InputError(ExitCode::kBadData, std::move(file), std::move(object_path), what) {}
};

class IoError : public Error {
 public:
  explicit IoError(const std::string& message) : Error(ExitCode::kIo, message) {}
};

// A failure while running; the message carries the last states that explain it.
class RuntimeFault : public Error {
 public:
  explicit RuntimeFault(const std::string& message) : Error(ExitCode::kRuntimeFault, message) {}
};

}  // namespace tempo
