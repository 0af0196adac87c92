// One name table per enum: the enum -> name and name -> enum conversions
// read the same table, so a value and its spelling are written once.
//
//   constexpr EnumNames<Colour, 2> kColourNames{{{Colour::kRed, "red"}, {Colour::kBlue, "blue"}}};
//   enum_name(kColourNames, Colour::kRed)              // "red"
//   parse_enum(kColourNames, "blue", "--colour", "colour")   // Colour::kBlue
//   parse_enum(kColourNames, "green", "--colour", "colour")
//     // throws OptionError("--colour", "unknown colour 'green' (red, blue)")
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "core/error.hpp"

namespace vitruvian {

template <class E, std::size_t N>
using EnumNames = std::array<std::pair<E, const char*>, N>;

/// The name of `value`; `fallback` for a value outside the table (a cast
/// integer), which a complete table never meets.
template <class E, std::size_t N>
constexpr const char* enum_name(const EnumNames<E, N>& table, E value,
                                const char* fallback = "unknown") {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return fallback;
}

/// The names in table order, joined by ", ": the valid choices of an option.
template <class E, std::size_t N>
std::string enum_choices(const EnumNames<E, N>& table) {
  std::string out;
  for (const auto& entry : table) {
    if (!out.empty()) out += ", ";
    out += entry.second;
  }
  return out;
}

/// The value named `name`, or OptionError(option, "unknown WHAT 'NAME' (choices)").
template <class E, std::size_t N>
E parse_enum(const EnumNames<E, N>& table, std::string_view name, const std::string& option,
             const char* what) {
  for (const auto& [v, n] : table)
    if (name == n) return v;
  throw OptionError(option, std::string("unknown ") + what + " '" + std::string(name) + "' (" +
                                enum_choices(table) + ")");
}

}  // namespace vitruvian
