#include "core/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace tempo {

std::string FormatDuration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld h %02ld min", t / 3600, (t % 3600) / 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld s", t);
  return buf;
}

double RemainingSeconds(double elapsed, long already_done, long done, long total) {
  const long this_run = done - already_done;
  return this_run > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(this_run) : NAN;
}

Progress::Progress(std::string label, long total, bool quiet, long already_done)
    : label_(std::move(label)),
      total_(total),
      already_done_(already_done),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

void Progress::Update(long done, const std::string& note) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (since < (tty_ ? 0.2 : 5.0) && done < total_) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = RemainingSeconds(elapsed, already_done_, done, total_);
  std::fprintf(stderr, "%s%s: %ld/%ld  elapsed %s  ETA %s%s%s%s", tty_ ? "\r" : "", label_.c_str(), done,
               total_, FormatDuration(elapsed).c_str(), FormatDuration(eta).c_str(), note.empty() ? "" : "  ",
               note.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::Finish(long done, const std::string& note) {
  if (quiet_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const char* cr = tty_ ? "\r" : "";
  const std::string tail = FormatDuration(elapsed) + (note.empty() ? "" : "  " + note);
  if (done >= total_)
    std::fprintf(stderr, "%s%s: %ld/%ld done in %s\n", cr, label_.c_str(), done, total_, tail.c_str());
  else
    std::fprintf(stderr, "%s%s: stopped at %ld/%ld after %s\n", cr, label_.c_str(), done, total_,
                 tail.c_str());
}

}  // namespace tempo
