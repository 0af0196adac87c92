// Progress on stderr for long jobs: a bar redrawn in place on a terminal,
// a line per tenth otherwise (logs stay short).
#pragma once

#include <string>

namespace vitruvian::app {

class Progress {
 public:
  explicit Progress(bool enabled);
  void update(const std::string& stage, int done, int total);
  void finish();

 private:
  bool enabled_;
  bool tty_;
  std::string stage_;
  int last_tenth_ = -1;
};

}  // namespace vitruvian::app
