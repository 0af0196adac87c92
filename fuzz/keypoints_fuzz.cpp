// Keypoint JSON / JSON Lines (pose::read_keypoint_sequence, read_keypoints).
#include "fuzz_input.hpp"
#include "pose/keypoints.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  const auto path = fuzz::as_file(data, size, ".json");
  fuzz::expect_result_or_error([&] { (void)pose::read_keypoint_sequence(path, 640, 480); });
  fuzz::expect_result_or_error([&] { (void)pose::read_keypoints(path); });
  return 0;
}
