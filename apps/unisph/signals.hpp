#pragma once
/// SIGINT / SIGTERM: the handler only records the signal; the run loop polls stop_requested()
/// after each step, then writes a last frame, the summary and the log and exits with 130.
/// The handler is installed with SA_RESETHAND: a second Ctrl-C terminates at once.

namespace unisph::cli {

/// Installs the handlers (sigaction) for SIGINT and SIGTERM.
void install_stop_handlers();
/// True once SIGINT or SIGTERM arrived.
bool stop_requested();
/// The signal that arrived (0 if none).
int stop_signal();
/// "SIGINT", "SIGTERM" or "signal N".
const char* signal_name(int sig);

}  // namespace unisph::cli
