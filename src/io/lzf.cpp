#include "io/lzf.hpp"

#include <string>

#include "core/error.hpp"

namespace vitruvian::io {

std::vector<char> lzf_decompress(std::span<const unsigned char> block, std::size_t size) {
  const auto at = [](std::size_t i) { return " at byte " + std::to_string(i); };
  std::vector<char> out;
  out.reserve(size);
  std::size_t i = 0;
  while (i < block.size()) {
    const unsigned ctrl = block[i++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const std::size_t n = ctrl + 1;
      if (n > block.size() - i) throw Error("LZF literal run cut off" + at(i - 1));
      if (n > size - out.size())
        throw Error("LZF data expands beyond " + std::to_string(size) + " bytes");
      out.insert(out.end(), block.begin() + static_cast<std::ptrdiff_t>(i),
                 block.begin() + static_cast<std::ptrdiff_t>(i + n));
      i += n;
      continue;
    }
    // A back reference: length (ctrl >> 5) + 2, 7 + 2 meaning "plus the next
    // byte"; offset ((ctrl & 31) << 8) + next byte + 1 back from the end.
    std::size_t n = ctrl >> 5;
    if (n == 7) {
      if (i >= block.size()) throw Error("LZF back reference cut off" + at(i - 1));
      n += block[i++];
    }
    n += 2;
    if (i >= block.size()) throw Error("LZF back reference cut off" + at(i - 1));
    const std::size_t offset = ((ctrl & 31u) << 8) + block[i++] + 1;
    if (offset > out.size())
      throw Error("LZF back reference" + at(i - 1) + " points " + std::to_string(offset) +
                  " bytes back, before the start");
    if (n > size - out.size())
      throw Error("LZF data expands beyond " + std::to_string(size) + " bytes");
    // Byte by byte: a reference may overlap the bytes it produces (a run).
    for (std::size_t k = 0, from = out.size() - offset; k < n; ++k) out.push_back(out[from + k]);
  }
  if (out.size() != size)
    throw Error("LZF data expands to " + std::to_string(out.size()) + " bytes, not " +
                std::to_string(size));
  return out;
}

}  // namespace vitruvian::io
