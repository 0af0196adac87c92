// Camera calibrations: OpenCV YAML/XML (body::Camera::load, depth::DepthCamera::load,
// depth::StereoRig::load), DepthAI calib.json and ROS camera_info pairs. The
// first byte picks the file kind; the rest is the file.
#include "body/camera.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vitruvian;
  if (size == 0) return 0;
  static const char* const kExtensions[] = {".yml", ".xml", ".json", ".yaml"};
  const auto path = fuzz::as_file(data + 1, size - 1, kExtensions[data[0] % 4]);
  fuzz::expect_result_or_error([&] { (void)body::Camera::load(path); });
  fuzz::expect_result_or_error([&] { (void)depth::DepthCamera::load(path); });
  fuzz::expect_result_or_error([&] { (void)depth::StereoRig::load(path); });
  if (data[0] % 4 == 3)
    fuzz::expect_result_or_error([&] { (void)depth::StereoRig::load_ros(path, path); });
  return 0;
}
