// PCD point clouds, ascii, binary and binary_compressed (depth::read_cloud).
#include "depth/point_cloud.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  const auto path = fuzz::as_file(data, size, ".pcd");
  fuzz::expect_result_or_error([&] { (void)depth::read_cloud(path); });
  return 0;
}
