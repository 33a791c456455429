// SIGINT and SIGTERM as a request to stop at the next safe point (a training after its iteration, a rollout
// after its tick), so that what was done is saved and every device is closed: while a StopSignals lives, the
// two signals set a flag that StopRequested() reads; the handlers before it come back when it goes.
#pragma once

namespace tempo {

class StopSignals {
 public:
  StopSignals();  // clears the flag
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

bool StopRequested();

}  // namespace tempo
