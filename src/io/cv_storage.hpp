// OpenCV FileStorage (YAML/XML calibration files) with the project's errors:
// a missing or unreadable file is one FileError, written files appear complete
// or not at all.
#pragma once

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>

namespace vitruvian::io {

/// Opens a YAML/XML file for reading; FileError "does not exist" or "is not an
/// OpenCV YAML/XML file".
cv::FileStorage read_storage(const std::filesystem::path& path);

/// Opens the file as above and runs `read` on it; a value OpenCV cannot
/// convert (a string where a matrix belongs, ...) becomes a FileError naming
/// the file instead of escaping as cv::Exception.
void read_storage(const std::filesystem::path& path,
                  const std::function<void(const cv::FileStorage&)>& read);

/// Writes a YAML/XML file (format by extension) atomically.
void write_storage(const std::filesystem::path& path,
                   const std::function<void(cv::FileStorage&)>& write);

}  // namespace vitruvian::io
