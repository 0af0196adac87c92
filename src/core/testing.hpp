// Test helpers shared by the modules' suites.
#pragma once

#include <exception>
#include <string>

#include "core/error.hpp"

namespace vitruvian::testing {

/// Runs f; returns the option named by the OptionError it throws, or "none".
template <class F>
std::string thrown_option(F&& f) {
  try {
    f();
  } catch (const OptionError& e) {
    return e.option();
  }
  return "none";
}

/// Runs f; returns the message of the FileError it throws, "none" when it
/// throws nothing, or "not a FileError: ..." for any other exception (a
/// reader's answer to bad input must be a FileError naming the file).
template <class F>
std::string file_error(F&& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a FileError: ") + e.what();
  }
  return "none";
}

}  // namespace vitruvian::testing
