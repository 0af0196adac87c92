// Tests only: an LZF compressor, so that tests can make binary_compressed
// files whose blocks use literal runs, short and long back references
// (greedy, the longest match within the 8 KiB window; slow, for small data).
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>

namespace vitruvian::testing {

inline std::string lzf_compress(const std::string& in) {
  std::string out, literals;
  const auto flush = [&] {
    for (std::size_t i = 0; i < literals.size(); i += 32) {
      const std::size_t n = std::min<std::size_t>(32, literals.size() - i);
      out += static_cast<char>(n - 1);
      out += literals.substr(i, n);
    }
    literals.clear();
  };
  for (std::size_t i = 0; i < in.size();) {
    std::size_t best = 0, best_offset = 0;
    for (std::size_t off = 1; off <= std::min<std::size_t>(i, 8192); ++off) {
      std::size_t n = 0;
      while (n < 264 && i + n < in.size() && in[i + n] == in[i - off + n]) ++n;
      if (n > best) best = n, best_offset = off;
    }
    if (best < 3) {
      literals += in[i++];
      continue;
    }
    flush();
    const std::size_t len = best - 2, off = best_offset - 1;
    if (len < 7) {
      out += static_cast<char>((len << 5) | (off >> 8));
    } else {
      out += static_cast<char>((7 << 5) | (off >> 8));
      out += static_cast<char>(len - 7);
    }
    out += static_cast<char>(off & 0xff);
    i += best;
  }
  flush();
  return out;
}

}  // namespace vitruvian::testing
