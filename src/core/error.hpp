// Errors a user can cause: a bad file, a bad option, an unreadable input.
// Each carries what it is about (file or option), and why; the CLI prints
// what() as one line and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace vitruvian {

/// Base of every error the user can cause and fix.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An option (struct field, command-line flag, config key) with a bad value.
class OptionError : public Error {
 public:
  OptionError(std::string option, const std::string& reason)
      : Error("option '" + option + "': " + reason), option_(std::move(option)) {}
  const std::string& option() const noexcept { return option_; }

 private:
  std::string option_;
};

/// A file that is missing, unreadable or malformed.
class FileError : public Error {
 public:
  FileError(std::string path, const std::string& reason)
      : Error("file '" + path + "': " + reason), path_(std::move(path)) {}
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

/// Throws OptionError(option, reason) unless ok.
inline void require(bool ok, const char* option, const std::string& reason) {
  if (!ok) throw OptionError(option, reason);
}

}  // namespace vitruvian
