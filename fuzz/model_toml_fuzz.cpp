// Body model TOML (body::BodyModel::parse).
#include "body/model.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vitruvian::fuzz::expect_result_or_error([&] {
    const auto model =
        vitruvian::body::BodyModel::parse(vitruvian::fuzz::as_text(data, size), "fuzz.toml");
    (void)model.to_toml();
  });
  return 0;
}
