// Ground-truth JSON Lines: the tracker's (evaluation::read_ground_truth), the
// localizer's gt.jsonl (read_localize_truth) and a real scene's reference.jsonl
// (read_people_reference); one input goes to all three.
#include "evaluation/ground_truth.hpp"
#include "evaluation/localize_metrics.hpp"
#include "evaluation/localize_real.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  const auto path = fuzz::as_file(data, size, ".jsonl");
  fuzz::expect_result_or_error([&] { (void)evaluation::read_ground_truth(path); });
  fuzz::expect_result_or_error([&] { (void)evaluation::read_localize_truth(path, "stereo"); });
  fuzz::expect_result_or_error([&] { (void)evaluation::read_people_reference(path); });
  return 0;
}
