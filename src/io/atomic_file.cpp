#include "io/atomic_file.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/error.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

void write_atomically(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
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
    fs::remove(tmp, ec);
    throw FileError(path.string(), "cannot move the finished file into place: " + ec.message());
  }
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
  return text;
}

void write_text_file(const fs::path& path, const std::string& text) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw FileError(path.string(), "cannot open for writing");
    out << text;
    out.close();
    if (!out) throw FileError(path.string(), "write failed (disk full?)");
  });
}

std::vector<fs::path> list_files(const fs::path& dir, const std::vector<std::string>& extensions) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end())
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vitruvian::io
