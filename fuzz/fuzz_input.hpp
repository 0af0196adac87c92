// What every fuzz target shares: the input as a file for readers that take a
// path, and the rule that vitruvian::Error is the expected answer to bad
// input while any other exception escaping a reader is a finding (abort).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "core/error.hpp"

namespace vitruvian::fuzz {

/// The input written to a file of this process named with `extension`
/// (".pcd", ...): readers choose the format by it.
inline std::filesystem::path as_file(const std::uint8_t* data, std::size_t size,
                                     const std::string& extension) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vitruvian-fuzz-" + std::to_string(::getpid()) + extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs `read`; a vitruvian::Error is a correct answer, anything else escaping aborts.
template <class Read>
void expect_result_or_error(Read&& read) {
  try {
    read();
  } catch (const vitruvian::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: %s escaped the reader: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: a non-std exception escaped the reader\n");
    std::abort();
  }
}

}  // namespace vitruvian::fuzz
