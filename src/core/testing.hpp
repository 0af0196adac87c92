// Test helpers shared by the modules' suites.
#pragma once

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

}  // namespace vitruvian::testing
