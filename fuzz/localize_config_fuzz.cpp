// Localization configuration TOML (localize::parse_localize_config).
#include "fuzz_input.hpp"
#include "localize/localize_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  fuzz::expect_result_or_error(
      [&] { (void)localize::parse_localize_config(fuzz::as_text(data, size), "fuzz.toml"); });
  return 0;
}
