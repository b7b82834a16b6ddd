#pragma once
/// Progress on stderr. On a terminal: one status line redrawn in place (\r), at most five
/// times a second. Otherwise (a log file, a pipe): a plain line at every 10 % of the simulated
/// time (at most one a second) and at least every 30 s. Quiet: nothing.
#include <string>

#include "unisph/solver/config.hpp"

namespace unisph::cli {

class Progress {
 public:
  Progress(bool quiet, double end_time);

  /// After each step; `elapsed` is the wall time of the run loop so far.
  void update(const StepStats& st, double elapsed);
  /// Prints a message on its own line (clearing the status line first). Not silenced by -q
  /// when `always`.
  void note(const std::string& message, bool always = false);
  /// Ends the status line (call before the closing messages).
  void finish();

 private:
  std::string status_line(const StepStats& st, double elapsed) const;

  bool quiet_, tty_;
  double end_;
  double last_draw_ = -1e300, last_line_ = 0;
  int next_decile_ = 1;
  bool drawn_ = false;
  std::size_t width_ = 0;
};

}  // namespace unisph::cli
