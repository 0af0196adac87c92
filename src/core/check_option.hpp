// Option checks that take the option's name from the code: the field is
// written once, and the error names exactly the field that failed (the
// model: COLMAP's CHECK_OPTION_* in util/logging.h).
//
//   void Options::check() const {
//     VITRUVIAN_CHECK_OPTION_GE(particles, 1);
//     VITRUVIAN_CHECK_OPTION_IN(ess_threshold, 0.0, 1.0);
//     VITRUVIAN_CHECK_OPTION_GE(threads, 0, "0: all hardware threads");
//   }
//
// A failing check throws OptionError("particles", "must be >= 1"); the
// optional last argument is a note appended in parentheses. The name is the
// field as written, so a struct whose options a config file spells
// differently ("filter.particles") keeps calling require() with that key.
#pragma once

#include <sstream>
#include <string>

#include "core/error.hpp"

namespace vitruvian::detail {

/// A bound as the message shows it (2.0 as "2", 1e-6 as "1e-06").
template <class T>
std::string option_bound_text(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline std::string option_note() { return {}; }
inline std::string option_note(const char* note) { return std::string(" (") + note + ")"; }

}  // namespace vitruvian::detail

#define VITRUVIAN_DETAIL_CHECK_OPTION(ok, field, what, ...) \
  ::vitruvian::require((ok), #field,                        \
                       std::string(what) + ::vitruvian::detail::option_note(__VA_ARGS__))

/// field >= bound.
#define VITRUVIAN_CHECK_OPTION_GE(field, bound, ...) \
  VITRUVIAN_DETAIL_CHECK_OPTION(                     \
      (field) >= (bound), field,                     \
      "must be >= " + ::vitruvian::detail::option_bound_text(bound) __VA_OPT__(, ) __VA_ARGS__)
/// field > bound.
#define VITRUVIAN_CHECK_OPTION_GT(field, bound, ...) \
  VITRUVIAN_DETAIL_CHECK_OPTION(                     \
      (field) > (bound), field,                      \
      "must be > " + ::vitruvian::detail::option_bound_text(bound) __VA_OPT__(, ) __VA_ARGS__)
/// lo <= field <= hi.
#define VITRUVIAN_CHECK_OPTION_IN(field, lo, hi, ...)                                          \
  VITRUVIAN_DETAIL_CHECK_OPTION((field) >= (lo) && (field) <= (hi), field,                     \
                                "must lie in [" + ::vitruvian::detail::option_bound_text(lo) + \
                                    ", " + ::vitruvian::detail::option_bound_text(hi) +        \
                                    "]" __VA_OPT__(, ) __VA_ARGS__)
/// lo <= field < hi.
#define VITRUVIAN_CHECK_OPTION_IN_RIGHT_OPEN(field, lo, hi, ...)                               \
  VITRUVIAN_DETAIL_CHECK_OPTION((field) >= (lo) && (field) < (hi), field,                      \
                                "must lie in [" + ::vitruvian::detail::option_bound_text(lo) + \
                                    ", " + ::vitruvian::detail::option_bound_text(hi) +        \
                                    "[" __VA_OPT__(, ) __VA_ARGS__)
/// Every element of the container `field` >= bound.
#define VITRUVIAN_CHECK_OPTION_EACH_GE(field, bound, ...)                                        \
  for (const auto& vitruvian_element_ : (field))                                                 \
  VITRUVIAN_DETAIL_CHECK_OPTION(vitruvian_element_ >= (bound), field,                            \
                                "every element must be >= " +                                    \
                                    ::vitruvian::detail::option_bound_text(bound) __VA_OPT__(, ) \
                                        __VA_ARGS__)
/// Every element of the container `field` in [lo, hi].
#define VITRUVIAN_CHECK_OPTION_EACH_IN(field, lo, hi, ...)                                \
  for (const auto& vitruvian_element_ : (field))                                          \
  VITRUVIAN_DETAIL_CHECK_OPTION(                                                          \
      vitruvian_element_ >= (lo) && vitruvian_element_ <= (hi), field,                    \
      "every element must lie in [" + ::vitruvian::detail::option_bound_text(lo) + ", " + \
          ::vitruvian::detail::option_bound_text(hi) + "]" __VA_OPT__(, ) __VA_ARGS__)
