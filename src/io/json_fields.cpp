#include "io/json_fields.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

using nlohmann::json;

std::string JsonOrigin::where(const std::string& what) const {
  return (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + what;
}

void JsonOrigin::fail(const std::string& what) const { throw FileError(file, where(what)); }

const json& JsonOrigin::at(const json& j, const std::string& key) const {
  if (!j.is_object() || !j.contains(key)) fail("'" + key + "' is missing");
  return j[key];
}

double JsonOrigin::number(const json& v, const std::string& what) const {
  if (!v.is_number()) fail(what + " is not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(what + " is not finite");
  return x;
}

long long JsonOrigin::whole(const json& v, const std::string& what, long long lo,
                            long long hi) const {
  const double x = number(v, what);
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi) || x != std::floor(x))
    fail(what + " must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
         "]");
  return static_cast<long long>(x);
}

std::string JsonOrigin::text(const json& v, const std::string& what) const {
  if (!v.is_string()) fail(what + " is not a string");
  return v.get<std::string>();
}

json parse_json(const std::string& text, const JsonOrigin& origin) {
  try {
    return json::parse(text);
  } catch (const json::exception& x) {  // parse errors, and numbers beyond double's range
    origin.fail(std::string("not valid JSON") +
                (x.id == 406 ? " (a number beyond the range of double)" : ""));
  }
}

void for_each_json_line(const std::string& text, const std::string& file,
                        const std::function<void(const json&, const JsonOrigin&)>& record) {
  std::istringstream in(text);
  std::string line;
  JsonOrigin o{file, 0};
  while (std::getline(in, line)) {
    ++o.line;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const json j = parse_json(line, o);
    try {
      record(j, o);
    } catch (const json::exception&) {
      o.fail("a field is missing or of the wrong type");
    }
  }
}

void read_json_lines(const std::filesystem::path& path,
                     const std::function<void(const json&, const JsonOrigin&)>& record) {
  for_each_json_line(read_text_file(path), path.string(), record);
}

}  // namespace vitruvian::io
