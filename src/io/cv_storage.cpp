#include "io/cv_storage.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

void check_storage_nesting(const std::string& text, const std::string& origin) {
  // Openings minus closings, never below 0: closings that OpenCV would read as
  // text (inside a string) cannot hide the openings that follow them.
  int depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i], next = i + 1 < text.size() ? text[i + 1] : '\0';
    const bool opens =
        c == '[' || c == '{' || (c == '<' && next != '/' && next != '?' && next != '!');
    const bool closes =
        c == ']' || c == '}' || (c == '<' && next == '/') || (c == '/' && next == '>');
    if (opens && ++depth > kMaxStorageNesting)
      throw FileError(origin,
                      "nests deeper than " + std::to_string(kMaxStorageNesting) + " levels");
    if (closes && depth > 0) --depth;
  }
}

namespace {

void check_matrices(const cv::FileNode& node, const std::string& origin) {
  if (node.isMap() && (!node["rows"].empty() || !node["cols"].empty())) {
    const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
    const bool counts =
        rows.isInt() && cols.isInt() && static_cast<int>(rows) >= 0 && static_cast<int>(cols) >= 0;
    if (!counts || !data.isSeq() ||
        static_cast<double>(static_cast<int>(rows)) * static_cast<int>(cols) >
            static_cast<double>(data.size()))
      throw FileError(origin,
                      "matrix '" + node.name() +
                          "' needs whole rows and cols and a data list of rows x cols values");
    return;
  }
  if (node.isMap() || node.isSeq())
    for (const cv::FileNode& child : node) check_matrices(child, origin);
}

}  // namespace

void check_storage_matrices(const cv::FileStorage& store, const std::string& origin) {
  check_matrices(store.root(), origin);
}

cv::FileStorage read_storage(const fs::path& path) {
  check_storage_nesting(read_text_file(path, kMaxConfigFileBytes), path.string());
  cv::FileStorage store;
  std::string why;
  try {
    store.open(path.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    why = ": " + e.err;  // a malformed file: reported below
  } catch (const std::length_error&) {
    // OpenCV's YAML parser can size a string from malformed text: reported below
  }
  if (!store.isOpened()) throw FileError(path.string(), "is not an OpenCV YAML/XML file" + why);
  check_storage_matrices(store, path.string());
  note_input(path);
  return store;
}

void read_storage(const fs::path& path, const std::function<void(const cv::FileStorage&)>& read) {
  const cv::FileStorage store = read_storage(path);
  try {
    read(store);
  } catch (const cv::Exception& e) {
    throw FileError(path.string(), std::string("holds a value OpenCV cannot read: ") + e.err);
  }
}

cv::Mat read_real_matrix(const cv::FileNode& node, const std::string& origin,
                         const std::string& key, double limit) {
  if (node.empty()) return {};
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    throw FileError(origin, "holds a value OpenCV cannot read ('" + key + "': " + e.err + ")");
  }
  if (m.empty()) throw FileError(origin, "'" + key + "' is not a matrix (rows, cols, dt, data)");
  if (m.depth() != CV_32F && m.depth() != CV_64F)
    throw FileError(origin, "'" + key + "' must be stored as floating point (dt: d or f)");
  m.convertTo(m, CV_64F);
  for (auto it = m.begin<double>(); it != m.end<double>(); ++it)
    if (!std::isfinite(*it) || std::abs(*it) > limit) {
      std::ostringstream s;
      s << "'" << key << "' holds " << *it << "; every value must be finite and at most " << limit
        << " in magnitude";
      throw FileError(origin, s.str());
    }
  return m;
}

void check_real(double v, double lo, double hi, const std::string& origin, const std::string& key) {
  if (std::isfinite(v) && v >= lo && v <= hi) return;
  std::ostringstream s;
  s << "'" << key << "' is " << v << "; it must be finite and lie in [" << lo << ", " << hi << "]";
  throw FileError(origin, s.str());
}

void write_storage(const fs::path& path, const std::function<void(cv::FileStorage&)>& write) {
  write_atomically(path, [&](const fs::path& tmp) {
    cv::FileStorage store(tmp.string(), cv::FileStorage::WRITE);
    if (!store.isOpened()) throw FileError(path.string(), "cannot be written");
    write(store);
  });
}

}  // namespace vitruvian::io
