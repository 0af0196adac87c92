#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace vitruvian::app {

Progress::Progress(bool enabled) : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}

void Progress::update(const std::string& stage, int done, int total) {
  if (!enabled_ || total <= 0) return;
  if (stage != stage_) {
    if (tty_ && !stage_.empty()) std::fputc('\n', stderr);
    stage_ = stage;
    last_tenth_ = -1;
  }
  if (tty_) {
    const int width = 30, filled = width * done / total;
    std::fprintf(stderr, "\r%-12s [%.*s%*s] %d/%d", stage.c_str(), filled,
                 "##############################", width - filled, "", done, total);
    std::fflush(stderr);
    return;
  }
  const int tenth = 10 * done / total;
  if (tenth != last_tenth_) {
    last_tenth_ = tenth;
    std::fprintf(stderr, "%s: %d/%d\n", stage.c_str(), done, total);
  }
}

void Progress::finish() {
  if (enabled_ && tty_ && !stage_.empty()) std::fputc('\n', stderr);
  stage_.clear();
}

}  // namespace vitruvian::app
