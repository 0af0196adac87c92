// OpenCV FileStorage (YAML/XML calibration files) with the project's errors:
// a missing or unreadable file is one FileError, written files appear complete
// or not at all.
#pragma once

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

namespace vitruvian::io {

/// The deepest nesting (YAML/JSON `[` `{`, XML elements, YAML block
/// collections) a calibration file may have: OpenCV's parsers recurse once
/// per level, so 40 000 levels overflow the stack. Calibrations nest two or
/// three levels deep.
inline constexpr int kMaxStorageNesting = 64;

/// FileError naming `origin` when `text` nests deeper than kMaxStorageNesting:
/// brackets and XML elements counted, and for YAML (any text not beginning
/// with '<' or '{', which OpenCV reads as XML or JSON) an upper bound of its
/// block nesting, which needs no brackets ("a:a:a:...", "- - - ...", keys
/// indented under keys).
void check_storage_nesting(const std::string& text, const std::string& origin);

/// FileError naming `origin` when a matrix node of `store` (a map with rows
/// or cols) lacks whole rows and cols or a data list of rows x cols values:
/// OpenCV allocates rows x cols before it reads the data.
void check_storage_matrices(const cv::FileStorage& store, const std::string& origin);

/// Opens a YAML/XML file of at most io::kMaxConfigFileBytes for reading;
/// FileError "does not exist", "is not a regular file", too large, too deeply
/// nested, a matrix claiming more elements than it holds, or "is not an
/// OpenCV YAML/XML file" (OpenCV's reason appended).
cv::FileStorage read_storage(const std::filesystem::path& path);

/// Opens the file as above and runs `read` on it; a value OpenCV cannot
/// convert (a string where a matrix belongs, ...) becomes a FileError naming
/// the file instead of escaping as cv::Exception.
void read_storage(const std::filesystem::path& path,
                  const std::function<void(const cv::FileStorage&)>& read);

/// A calibration matrix (camera matrix, distortion, R, T) as CV_64F; empty
/// when the node is. FileError naming the file and `key` unless it is stored
/// as floating point (dt: d or f; OpenCV saturates integer matrices such as
/// dt: u to their type's range without a word) and every value is finite
/// and at most `limit` in magnitude (1e308 focal lengths overflow later).
cv::Mat read_real_matrix(const cv::FileNode& node, const std::string& origin,
                         const std::string& key, double limit = 1e6);

/// FileError(origin) naming `key` unless v is finite and within [lo, hi].
void check_real(double v, double lo, double hi, const std::string& origin, const std::string& key);

/// Writes a YAML/XML file (format by extension) atomically.
void write_storage(const std::filesystem::path& path,
                   const std::function<void(cv::FileStorage&)>& write);

}  // namespace vitruvian::io
