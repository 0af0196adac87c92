// JSON and JSON Lines files read with the project's errors: every failure is
// a FileError naming the file, the line (JSON Lines) and the field, never
// nlohmann's own exception text.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace vitruvian::io {

/// Where a JSON value was read.
struct JsonOrigin {
  std::string file;
  int line = 0;  ///< 1-based line of a JSON Lines file; 0: a whole-file JSON

  /// "line N: what" (just "what" for a whole file).
  std::string where(const std::string& what) const;
  /// Throws FileError(file, where(what)).
  [[noreturn]] void fail(const std::string& what) const;
  /// j[key] of an object; fails "'key' is missing" otherwise.
  const nlohmann::json& at(const nlohmann::json& j, const std::string& key) const;
  /// A finite number; fails "what is not a number" / "what is not finite".
  double number(const nlohmann::json& v, const std::string& what) const;
  /// A whole number in [lo, hi]; fails naming the range otherwise.
  long long whole(const nlohmann::json& v, const std::string& what, long long lo,
                  long long hi) const;
  /// A string; fails "what is not a string".
  std::string text(const nlohmann::json& v, const std::string& what) const;
};

/// `text` parsed; fails "not valid JSON" (a number beyond double's range,
/// such as 1e999, said so).
nlohmann::json parse_json(const std::string& text, const JsonOrigin& origin);

/// Calls record(j, origin) with each non-blank line of `text` (a JSON Lines
/// file named `file`) parsed. A line that is no JSON fails naming the line; a
/// nlohmann::json::exception that `record` lets escape (a missing key or a
/// wrong type it did not check) becomes a FileError naming the line too.
void for_each_json_line(
    const std::string& text, const std::string& file,
    const std::function<void(const nlohmann::json&, const JsonOrigin&)>& record);

/// for_each_json_line on the file `path` (read_text_file's bounds).
void read_json_lines(const std::filesystem::path& path,
                     const std::function<void(const nlohmann::json&, const JsonOrigin&)>& record);

}  // namespace vitruvian::io
