// A JSON Lines result file that streams: written under its final name from
// the first record, every record appended and flushed as it is made, so that
// an interrupted or killed run leaves every finished frame in a valid prefix.
// finish() appends the closing record {"type": "summary", "complete": true,
// ...}: a file without it is the prefix of a run that did not finish
// (docs/reliability.md, "Outputs and interruptions").
#pragma once

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace vitruvian::io {

class JsonLinesWriter {
 public:
  /// Creates (or replaces) `path` after check_output_path(path); FileError
  /// naming it when it cannot be opened.
  explicit JsonLinesWriter(const std::filesystem::path& path);
  JsonLinesWriter(const JsonLinesWriter&) = delete;
  JsonLinesWriter& operator=(const JsonLinesWriter&) = delete;
  ~JsonLinesWriter();

  /// Appends one record (nlohmann::json or ordered_json) as one line and
  /// flushes it; FileError when the write fails (a full disk).
  template <class Json>
  void write(const Json& record) {
    write_line(record.dump());
  }
  /// Appends one line of JSON text (no newline in it) and flushes it; a
  /// failed write is cut back to the last whole record.
  void write_line(const std::string& json);
  /// Appends the summary record (`summary` plus "type": "summary" and
  /// "complete": true) and closes the file, checking that it closed cleanly.
  void finish(nlohmann::json summary);
  int records() const { return records_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  long bytes_ = 0;  ///< of whole records
  int records_ = 0;
};

}  // namespace vitruvian::io
