// Result files appear complete or not at all: written under a temporary name
// in the same folder, then renamed (DESIGN.md, "Conventions"). Outputs cannot
// hurt: a path that names an input of the run, a device, a FIFO, a folder or
// a symlink leading out of its folder is refused before anything is written
// (docs/reliability.md, "Outputs and interruptions").
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace vitruvian::io {

/// Remembers `path` as an input of this run (every reader of io calls it), so
/// that no output replaces it.
void note_input(const std::filesystem::path& path);

/// FileError naming `path` unless it may receive a result file: absent, or a
/// regular file that is no input of the run (note_input), or a symlink to
/// such a file in the same folder.
void check_output_path(const std::filesystem::path& path);

/// Calls write(tmp) with a temporary path beside `path`, then renames it to
/// `path`. If write throws or leaves no file, the temporary is removed and
/// a FileError naming `path` is thrown. Creates missing parent folders;
/// check_output_path(path) first.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// write_atomically through a binary std::ofstream: `write` fills the stream;
/// a stream that fails, or does not close cleanly (a full disk shows there),
/// is a FileError naming `path`, and nothing is left under `path`.
void write_stream_atomically(const std::filesystem::path& path,
                             const std::function<void(std::ostream& out)>& write);

/// Text files read whole (JSON Lines, BVH, keypoints) are at most this large:
/// an hour tracked at 30 fps is about 40 MB of JSON Lines.
inline constexpr std::uintmax_t kMaxTextFileBytes = std::uintmax_t{1} << 28;  // 256 MiB
/// Configuration files (TOML, calibrations) are at most this large; the
/// largest the project ships is a few KB.
inline constexpr std::uintmax_t kMaxConfigFileBytes = std::uintmax_t{1} << 20;  // 1 MiB

/// The size in bytes of the regular file `path` (symbolic links followed);
/// FileError "does not exist" or "is not a regular file" (a folder, a device
/// such as /dev/zero or a FIFO: read forever or not at all).
std::uintmax_t regular_file_size(const std::filesystem::path& path);

/// The whole file as text; FileError as regular_file_size, "is larger than
/// N bytes" beyond `max_bytes`, or "cannot open".
std::string read_text_file(const std::filesystem::path& path,
                           std::uintmax_t max_bytes = kMaxTextFileBytes);

/// The files in `dir` whose extension (lower-cased) is one of `extensions`
/// (".png", ...), in name order.
std::vector<std::filesystem::path> list_files(const std::filesystem::path& dir,
                                              const std::vector<std::string>& extensions);

/// Writes text to `path` atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace vitruvian::io
