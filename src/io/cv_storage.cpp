#include "io/cv_storage.hpp"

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

void write_storage(const fs::path& path, const std::function<void(cv::FileStorage&)>& write) {
  write_atomically(path, [&](const fs::path& tmp) {
    cv::FileStorage store(tmp.string(), cv::FileStorage::WRITE);
    if (!store.isOpened()) throw FileError(path.string(), "cannot be written");
    write(store);
  });
}

}  // namespace vitruvian::io
