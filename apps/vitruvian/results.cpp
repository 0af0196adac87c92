// The shared parts of a command's results: the output folder, the previous
// run's files, the exit status of a run that stopped.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "core/stop_signal.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::app {

namespace fs = std::filesystem;

void make_output_dir(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw OptionError("--out", "'" + out.string() + "' is a file, not a folder");
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw OptionError("--out", "cannot create folder '" + out.string() +
                                   "': " + (ec ? ec.message() : std::string("not a folder")));
  if (::access(out.c_str(), W_OK | X_OK) != 0)
    throw OptionError("--out", "folder '" + out.string() + "' is not writable");
}

void start_results(const std::vector<fs::path>& files) {
  for (const auto& f : files) io::check_output_path(f);
  for (const auto& f : files) {
    std::error_code ec;
    if (fs::is_regular_file(fs::symlink_status(f, ec)) && !fs::remove(f, ec))
      throw FileError(f.string(), "cannot remove the previous run's file: " + ec.message());
  }
}

int finish_status(int signal, const std::string& ended, const std::string& input, int frames) {
  if (signal) {
    std::fprintf(stderr, "vitruvian: interrupted by %s after %d frames; the results hold them\n",
                 stop_signal_name(signal), frames);
    return 128 + signal;
  }
  if (!ended.empty())
    throw Error("input " + input + " " + ended + "; the results hold the frames read");
  return 0;
}

}  // namespace vitruvian::app
