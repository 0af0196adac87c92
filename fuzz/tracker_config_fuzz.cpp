// Tracker configuration TOML (pose::parse_tracker_config), written back and read again.
#include "fuzz_input.hpp"
#include "pose/tracker_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  fuzz::expect_result_or_error([&] {
    const auto options = pose::parse_tracker_config(fuzz::as_text(data, size), "fuzz.toml");
    (void)pose::parse_tracker_config(pose::format_tracker_config(options), "fuzz-back.toml");
  });
  return 0;
}
