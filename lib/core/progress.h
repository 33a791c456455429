// Progress with an ETA on stderr for long work: a line updated in place on a terminal, a line every few
// seconds otherwise (logs of batch jobs), and nothing when quiet.
#pragma once

#include <chrono>
#include <string>

namespace tempo {

class Progress {
 public:
  // `already_done`: the work a resumed run found done; the ETA extrapolates only from this run's rate.
  Progress(std::string label, long total, bool quiet = false, long already_done = 0);
  void Update(long done, const std::string& note = "");
  // The last line: "N/N done in ..." when `done` reached the total, else "stopped at D/N after ...".
  void Finish(long done, const std::string& note = "");

 private:
  std::string label_;
  long total_, already_done_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

// The seconds left when `done` of `total` are done after `elapsed` seconds of a run that started at
// `already_done`: NaN (printed "?") until this run has done some.
double RemainingSeconds(double elapsed, long already_done, long done, long total);

// "1 h 02 min", "3 min 05 s", "12 s".
std::string FormatDuration(double seconds);

}  // namespace tempo
