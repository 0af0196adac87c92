#include "io/atomic_file.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <system_error>

#include "core/error.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

namespace {

std::mutex inputs_mutex;
std::vector<fs::path>& inputs() {
  static std::vector<fs::path> paths;
  return paths;
}

bool is_input(const fs::path& path) {
  std::lock_guard lock(inputs_mutex);
  std::error_code ec;
  for (const auto& in : inputs())
    if (fs::equivalent(in, path, ec)) return true;
  return false;
}

}  // namespace

void note_input(const fs::path& path) {
  std::lock_guard lock(inputs_mutex);
  inputs().push_back(fs::absolute(path));
}

void check_output_path(const fs::path& path) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (!fs::exists(link)) return;
  if (fs::is_symlink(link)) {
    const fs::path target = fs::weakly_canonical(path, ec);
    const fs::path folder = fs::weakly_canonical(fs::absolute(path).parent_path(), ec);
    if (target.parent_path() != folder)
      throw FileError(path.string(), "is a symlink out of its folder (to '" + target.string() +
                                         "'); refusing to write through it");
  }
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw FileError(path.string(), "is a folder, not a result file");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw FileError(path.string(),
                    "is a device, FIFO or socket, not a file; refusing to "
                    "replace it");
  if (is_input(path))
    throw FileError(path.string(),
                    "is an input of this run; refusing to "
                    "overwrite it");
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  check_output_path(path);
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw FileError(path.string(), "cannot create its folder: " + ec.message());
  }
  // Keep the extension: writers such as cv::imwrite choose the format by it.
  fs::path tmp = path;
  tmp.replace_filename("." + path.stem().string() + ".partial" + path.extension().string());
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  if (!fs::exists(tmp)) throw FileError(path.string(), "the writer produced no file");
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove() sets ec again
    fs::remove(tmp, ec);
    throw FileError(path.string(), "cannot move the finished file into place: " + why);
  }
}

void write_stream_atomically(const fs::path& path,
                             const std::function<void(std::ostream& out)>& write) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out)
      throw FileError(path.string(),
                      std::string("cannot open for writing: ") + std::strerror(errno));
    errno = 0;
    write(out);
    if (!out)
      throw FileError(path.string(), std::string("write failed: ") +
                                         (errno ? std::strerror(errno) : "disk full?"));
    errno = 0;
    out.close();
    if (!out)
      throw FileError(path.string(), std::string("write failed: ") +
                                         (errno ? std::strerror(errno) : "disk full?"));
  });
}

std::uintmax_t regular_file_size(const fs::path& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw FileError(path.string(), "does not exist");
  if (!fs::is_regular_file(status)) throw FileError(path.string(), "is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw FileError(path.string(), "cannot be read: " + ec.message());
  return size;
}

std::string read_text_file(const fs::path& path, std::uintmax_t max_bytes) {
  const std::uintmax_t size = regular_file_size(path);
  if (size > max_bytes)
    throw FileError(path.string(), "is larger than " + std::to_string(max_bytes) + " bytes (" +
                                       std::to_string(size) + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot open");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(in.gcount()));  // a file that shrank meanwhile
  note_input(path);
  return text;
}

void write_text_file(const fs::path& path, const std::string& text) {
  write_stream_atomically(path, [&](std::ostream& out) { out << text; });
}

std::vector<fs::path> list_files(const fs::path& dir, const std::vector<std::string>& extensions) {
  std::vector<fs::path> out;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw FileError(dir.string(), "cannot list the folder: " + ec.message());
  for (const auto& e : it) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end())
      out.push_back(e.path());
  }
  // By the names as strings (one folder: the same order), which is far
  // cheaper than path::compare, which splits every path into components.
  std::sort(out.begin(), out.end(),
            [](const fs::path& a, const fs::path& b) { return a.native() < b.native(); });
  return out;
}

}  // namespace vitruvian::io
