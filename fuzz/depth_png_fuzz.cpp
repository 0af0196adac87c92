// 16-bit depth PNG (depth::read_depth_png), amplitude images (read_amplitude)
// and PNG disparity truth (read_disparity_truth).
#include "depth/disparity.hpp"
#include "depth/tof.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  const auto path = fuzz::as_file(data, size, ".png");
  fuzz::expect_result_or_error([&] { (void)depth::read_depth_png(path); });
  fuzz::expect_result_or_error([&] { (void)depth::read_amplitude(path); });
  fuzz::expect_result_or_error([&] { (void)depth::read_disparity_truth(path, 4.0); });
  return 0;
}
