// SIGINT and SIGTERM as a request to stop: a long run (track, localize)
// finishes the frame in hand, closes every result validly and exits with
// 128 + the signal's number (130, 143). A second signal of the same kind
// ends the process at once (the default action is restored by the first).
#pragma once

#include <csignal>

namespace vitruvian {

namespace detail {
inline volatile std::sig_atomic_t stop_signal_number = 0;
inline void on_stop_signal(int sig) {
  stop_signal_number = sig;
  std::signal(sig, SIG_DFL);
}
}  // namespace detail

/// Installs the handler for SIGINT and SIGTERM.
inline void install_stop_signals() {
  detail::stop_signal_number = 0;
  std::signal(SIGINT, detail::on_stop_signal);
  std::signal(SIGTERM, detail::on_stop_signal);
}

/// The signal that asked to stop (SIGINT, SIGTERM), 0 while none did.
inline int stop_signal() { return detail::stop_signal_number; }

/// "SIGINT", "SIGTERM", else "signal".
inline const char* stop_signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal";
}

}  // namespace vitruvian
