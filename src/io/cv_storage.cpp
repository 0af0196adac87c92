#include "io/cv_storage.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void too_deep(const std::string& origin) {
  throw FileError(origin, "nests deeper than " + std::to_string(kMaxStorageNesting) + " levels");
}

/// At most the block collections one YAML line opens in OpenCV's parser:
/// each ':' (a key ends, its value may be a map: "a:a:a:..." nests a level
/// per two bytes) and each '-' where a value starts (a sequence: "-----..."
/// nests a level per byte). Quotes, comments and brackets do not stop the
/// count, as they do not always stop the parser (a key is read up to its
/// ':' whatever it holds): an upper bound is what the check needs.
int yaml_line_levels(const std::string& text, std::size_t begin, std::size_t end) {
  int levels = 0;
  bool value_start = true;
  for (std::size_t i = begin; i < end; ++i) {
    const char c = text[i];
    if (c == ':' || (c == '-' && value_start)) {
      ++levels;
      value_start = true;
    } else if (c != ' ') {
      value_start = false;
    }
  }
  return levels;
}

/// YAML block collections nest without brackets, and OpenCV's parser
/// recurses once per level (about 40 000 levels, 80 kB of "- ", overflow
/// its stack). A bound per line: the levels the enclosing line (the last
/// one less indented) and those around it opened, plus the line's own.
void check_yaml_block_nesting(const std::string& text, const std::string& origin) {
  std::vector<std::pair<std::size_t, int>> open;  // indentation, levels up to and with that line
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    // Blank and comment lines are skipped, as the parser skips them.
    const std::size_t first = text.find_first_not_of(" \t\r", begin);
    if (first < end && text[first] != '#') {
      const std::size_t indent = first - begin;
      while (!open.empty() && open.back().first >= indent) open.pop_back();
      const int levels =
          (open.empty() ? 0 : open.back().second) + yaml_line_levels(text, first, end);
      if (levels > kMaxStorageNesting) too_deep(origin);
      open.emplace_back(indent, levels);
    }
    begin = end + 1;
  }
}

}  // namespace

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
    if (opens && ++depth > kMaxStorageNesting) too_deep(origin);
    if (closes && depth > 0) --depth;
  }
  // OpenCV takes a text beginning with '<' (after a byte order mark) as XML
  // and one beginning with '{' as JSON, whose nesting is all counted above;
  // anything else reaches its YAML parser or none.
  const std::size_t first = text.rfind("\xef\xbb\xbf", 0) == 0 ? 3 : 0;
  if (first >= text.size() || (text[first] != '<' && text[first] != '{'))
    check_yaml_block_nesting(text, origin);
}

namespace {

/// `name`: the node's key, or where it is; never node.name(), which fails an
/// assertion on the root (the top-level map of a file whose top-level keys
/// hold rows and cols, a fuzz finding).
void check_matrices(const cv::FileNode& node, const std::string& name, const std::string& origin) {
  if (node.isMap() && (!node["rows"].empty() || !node["cols"].empty())) {
    const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
    const bool counts =
        rows.isInt() && cols.isInt() && static_cast<int>(rows) >= 0 && static_cast<int>(cols) >= 0;
    if (!counts || !data.isSeq() ||
        static_cast<double>(static_cast<int>(rows)) * static_cast<int>(cols) >
            static_cast<double>(data.size()))
      throw FileError(
          origin,
          "matrix " + name + " needs whole rows and cols and a data list of rows x cols values");
    return;
  }
  std::size_t i = 0;
  if (node.isMap())
    for (const cv::FileNode& child : node) check_matrices(child, "'" + child.name() + "'", origin);
  else if (node.isSeq())
    for (const cv::FileNode& child : node)
      check_matrices(child, name + "[" + std::to_string(i++) + "]", origin);
}

}  // namespace

void check_storage_matrices(const cv::FileStorage& store, const std::string& origin) {
  try {
    check_matrices(store.root(), "at the top level", origin);
  } catch (const cv::Exception& e) {
    // Any other node OpenCV's parser may leave inconsistent on malformed
    // text: the file is no storage we can trust.
    throw FileError(origin, "is not an OpenCV YAML/XML file: " + e.err);
  }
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
