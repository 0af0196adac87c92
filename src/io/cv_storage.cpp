#include "io/cv_storage.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

cv::FileStorage read_storage(const fs::path& path) {
  if (!fs::exists(path)) throw FileError(path.string(), "does not exist");
  cv::FileStorage store;
  try {
    store.open(path.string(), cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    // A malformed file: the check below reports it.
  }
  if (!store.isOpened()) throw FileError(path.string(), "is not an OpenCV YAML/XML file");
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
