#include "io/jsonl_writer.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

namespace {
std::string why(const char* what) {
  return std::string(what) + ": " + (errno ? std::strerror(errno) : "unknown error");
}
}  // namespace

JsonLinesWriter::JsonLinesWriter(const std::filesystem::path& path) : path_(path) {
  check_output_path(path);
  errno = 0;
  file_ = std::fopen(path.string().c_str(), "w");
  if (!file_) throw FileError(path.string(), why("cannot open for writing"));
  // Unbuffered: each record goes to the file whole or is cut back, and
  // nothing is left in a buffer for fclose to write after a failure.
  std::setvbuf(file_, nullptr, _IONBF, 0);
}

JsonLinesWriter::~JsonLinesWriter() {
  if (file_) std::fclose(file_);  // a prefix without the summary: the run did not finish
}

void JsonLinesWriter::write_line(const std::string& json) {
  if (!file_) throw FileError(path_.string(), "is already closed");
  const std::string line = json + "\n";
  errno = 0;
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    const std::string reason = why("write failed");
    // Back to the last whole record: the file stays a valid prefix.
    [[maybe_unused]] const int cut = ::ftruncate(::fileno(file_), bytes_);
    throw FileError(path_.string(), reason);
  }
  bytes_ += static_cast<long>(line.size());
  ++records_;
}

void JsonLinesWriter::finish(nlohmann::json summary) {
  summary["type"] = "summary";
  summary["complete"] = true;
  write(summary);
  errno = 0;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw FileError(path_.string(), why("cannot be closed"));
}

}  // namespace vitruvian::io
