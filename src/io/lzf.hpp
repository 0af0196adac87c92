// LZF decompression (Marc Lehmann's liblzf format), the compression of PCL's
// binary_compressed PCD files. Written here rather than linked (Debian's
// liblzf): the format is a dozen lines, and every bound a hostile file could
// break is checked in them.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace vitruvian::io {

/// The most an LZF block can expand: a 3-byte back reference yields at most
/// 264 bytes, so C compressed bytes hold at most 88 C (a bound on a header's
/// claim checked before allocating).
inline constexpr std::size_t kLzfMaxRatio = 88;

/// The `size` bytes `block` expands to. Throws vitruvian::Error saying what
/// is wrong when it expands to more or fewer bytes, a literal run or a back
/// reference is cut off by the block's end, or a back reference points
/// before the start of the output; the caller names the file.
std::vector<char> lzf_decompress(std::span<const unsigned char> block, std::size_t size);

}  // namespace vitruvian::io
