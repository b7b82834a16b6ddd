#include "signals.hpp"

#include <csignal>
#include <cstring>

namespace unisph::cli {

namespace {
// The only process-wide mutable state of the CLI, as signals are process-wide.
volatile std::sig_atomic_t received = 0;

extern "C" void on_stop_signal(int sig) { received = sig; }
}  // namespace

void install_stop_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return received != 0; }
int stop_signal() { return received; }

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
  }
}

}  // namespace unisph::cli
