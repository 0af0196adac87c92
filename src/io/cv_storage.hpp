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

/// Writes a YAML/XML file (format by extension) atomically.
void write_storage(const std::filesystem::path& path,
                   const std::function<void(cv::FileStorage&)>& write);

}  // namespace vitruvian::io
