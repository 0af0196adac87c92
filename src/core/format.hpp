// printf-style formatting into a std::string, for the reports that print
// themselves (GCC 12's standard library has no std::format).
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace vitruvian {

[[gnu::format(printf, 1, 2)]] inline std::string strprintf(const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out(static_cast<std::size_t>(n > 0 ? n : 0), '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, again);
  va_end(again);
  return out;
}

/// "[a, b, c]": the numbers of a vector (anything with size() and []), each by `format`.
template <class Vector>
std::string bracketed(const Vector& v, const char* format = "%.4g") {
  std::string out = "[";
  for (decltype(v.size()) i = 0; i < v.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, static_cast<double>(v[i]));
    out += (i > 0 ? ", " : "") + std::string(buf);
  }
  return out + "]";
}

}  // namespace vitruvian
