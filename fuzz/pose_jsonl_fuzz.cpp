// Pose JSON Lines (body::read_pose_jsonl).
#include "body/motion_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  const auto path = fuzz::as_file(data, size, ".jsonl");
  fuzz::expect_result_or_error([&] { (void)body::read_pose_jsonl(path); });
  return 0;
}
