// Progress with an ETA on stderr for long work: a line updated in place on a terminal, a line every few
// seconds otherwise (logs of batch jobs), and nothing when quiet.
#pragma once

#include <chrono>
#include <string>

namespace tempo {

class Progress {
 public:
  Progress(std::string label, long total, bool quiet = false);
  void Update(long done, const std::string& note = "");
  void Finish(const std::string& note = "");

 private:
  std::string label_;
  long total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

// "1 h 02 min", "3 min 05 s", "12 s".
std::string FormatDuration(double seconds);

}  // namespace tempo
