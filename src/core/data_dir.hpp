// Where the external data sets are (../shared/data beside the checkout):
// the --data option, else $VITRUVIAN_DATA, else ../shared/data or
// ../../shared/data from the working folder; empty when none exists.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/error.hpp"

namespace vitruvian {

inline std::string find_data_dir(const std::string& option_value) {
  namespace fs = std::filesystem;
  if (!option_value.empty()) {
    if (!fs::is_directory(option_value))
      throw OptionError("--data", "'" + option_value + "' is not a folder");
    return option_value;
  }
  if (const char* env = std::getenv("VITRUVIAN_DATA"); env && *env && fs::is_directory(env))
    return env;
  for (const char* guess : {"../shared/data", "../../shared/data"})
    if (fs::is_directory(guess)) return fs::absolute(guess).lexically_normal().string();
  return {};
}

}  // namespace vitruvian
