// BVH (body::BvhSkeleton::parse), its joint positions, and the retargeting of
// a take whose joints a known map names onto the generic model.
#include "body/motion_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  static const body::BodyModel model = body::BodyModel::generic_adult();
  fuzz::expect_result_or_error([&] {
    const auto skeleton = body::BvhSkeleton::parse(fuzz::as_text(data, size), "fuzz.bvh");
    for (std::size_t f = 0; f < skeleton.motion.size() && f < 4; ++f)
      (void)skeleton.joint_positions(f);
    if (const auto map = body::BvhJointMap::detect(skeleton))
      (void)body::import_bvh(skeleton, model, *map);
  });
  return 0;
}
