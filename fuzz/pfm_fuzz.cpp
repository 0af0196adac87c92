// PFM disparity images (depth::read_pfm, read_disparity_truth).
#include "depth/disparity.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  const auto path = fuzz::as_file(data, size, ".pfm");
  fuzz::expect_result_or_error([&] { (void)depth::read_pfm(path); });
  return 0;
}
