// Result files appear complete or not at all: written under a temporary name
// in the same folder, then renamed (DESIGN.md, "Conventions").
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace vitruvian::io {

/// Calls write(tmp) with a temporary path beside `path`, then renames it to
/// `path`. If write throws or leaves no file, the temporary is removed and
/// a FileError naming `path` is thrown. Creates missing parent folders.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// The whole file as text; FileError "does not exist" / "cannot open".
std::string read_text_file(const std::filesystem::path& path);

/// The files in `dir` whose extension (lower-cased) is one of `extensions`
/// (".png", ...), in name order.
std::vector<std::filesystem::path> list_files(const std::filesystem::path& dir,
                                              const std::vector<std::string>& extensions);

/// Writes text to `path` atomically.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace vitruvian::io
