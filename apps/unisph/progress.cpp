#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "outputs.hpp"

namespace unisph::cli {

namespace {

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

}  // namespace

Progress::Progress(bool quiet, double end_time)
    : quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1), end_(end_time), last_line_(monotonic_seconds()) {}

std::string Progress::status_line(const StepStats& st, double elapsed) const {
  const double frac = end_ > 0 ? std::clamp(st.t / end_, 0.0, 1.0) : 1.0;
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : NAN;
  std::string its;
  for (std::size_t k = 0; k < st.solves.size(); ++k) {
    if (k) its += '+';
    its += std::to_string(st.solves[k].iterations);
  }
  char buf[200];
  std::snprintf(buf, sizeof buf, "step %lld  t %.4g/%.4g s  %5.1f%%  dt %.2e  it %s  rho_err %.3f%%  ETA %s",
                static_cast<long long>(st.step), st.t, end_, 100 * frac, st.dt, its.c_str(),
                100 * st.density_error, duration_text(eta).c_str());
  return buf;
}

void Progress::update(const StepStats& st, double elapsed) {
  if (quiet_) return;
  const double now = monotonic_seconds();
  if (tty_) {
    if (now - last_draw_ < 0.2 && st.t < end_ * (1 - 1e-9)) return;  // the last step is always drawn
    last_draw_ = now;
    std::string line = status_line(st, elapsed);
    const std::size_t len = line.size();
    if (len < width_) line.append(width_ - len, ' ');
    width_ = len;
    std::fprintf(stderr, "\r%s", line.c_str());
    std::fflush(stderr);
    drawn_ = true;
    return;
  }
  const double frac = end_ > 0 ? st.t / end_ : 1.0;
  // A line at every 10 % (at most one a second, so that short runs stay quiet) and at least
  // every 30 s.
  bool due = now - last_line_ >= 30.0;
  bool decile = false;
  while (next_decile_ <= 10 && frac >= 0.1 * next_decile_ - 1e-9) {
    ++next_decile_;
    decile = true;
  }
  if (decile && now - last_line_ >= 1.0) due = true;
  if (!due) return;
  last_line_ = now;
  std::fprintf(stderr, "unisph: %s\n", status_line(st, elapsed).c_str());
  std::fflush(stderr);
}

void Progress::note(const std::string& message, bool always) {
  if (quiet_ && !always) return;
  finish();
  std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  if (drawn_) {
    std::fprintf(stderr, "\n");
    std::fflush(stderr);
    drawn_ = false;
    width_ = 0;
  }
}

}  // namespace unisph::cli
