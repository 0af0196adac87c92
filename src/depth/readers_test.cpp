// Bad input to the depth readers (issue 19): every header claim is bounded by
// the file's real size and the stated limits before anything is allocated,
// and every answer is a FileError naming the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/testing.hpp"
#include "depth/disparity.hpp"
#include "depth/point_cloud.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"
#include "io/lzf_testing.hpp"

namespace vd = vitruvian::depth;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using vitruvian::testing::file_error;

namespace {

fs::path write(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_depth_readers";
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
  return dir / name;
}

std::string pcd_header(const std::string& size, const std::string& type, const std::string& points,
                       const std::string& data) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE " + size + "\nTYPE " + type +
         "\nCOUNT 1 1 1\nWIDTH " + points + "\nHEIGHT 1\nPOINTS " + points + "\nDATA " + data +
         "\n";
}

TEST(CloudReaders, PcdFieldSizesMustBeThoseOfTheirType) {
  for (const auto& [size, type] :
       {std::pair{"0 0 0", "F F F"}, std::pair{"-4 4 4", "F F F"}, std::pair{"2 2 2", "F F F"},
        std::pair{"2000000000 4 4", "F F F"}, std::pair{"4 4 4", "X F F"},
        std::pair{"8 8 8", "I I I"}}) {
    const auto path =
        write("size.pcd", pcd_header(size, type, "2", "binary") + std::string(24, '\0'));
    const std::string e = file_error([&] { vd::read_cloud(path); });
    EXPECT_THAT(e, HasSubstr(path.string())) << size << " / " << type;
    EXPECT_THAT(e, HasSubstr("field 'x' has TYPE")) << size << " / " << type;
  }
}

TEST(CloudReaders, APointCountBeyondTheFileIsRefusedBeforeAllocating) {
  for (const char* data : {"binary", "ascii"}) {
    const auto path =
        write("many.pcd", pcd_header("4 4 4", "F F F", "1000000000", data) + "1 2 3\n");
    EXPECT_THAT(file_error([&] { vd::read_cloud(path); }), HasSubstr("claims 1000000000 points"))
        << data;
  }
  const auto ply = write("many.ply",
                         "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
                         "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(ply); }), HasSubstr("claims 1000000000 points"));
}

/// A PCD of x y z (F 4) stored binary_compressed: the two sizes as given, then `block`.
std::string compressed_pcd(long points, std::uint32_t compressed, std::uint32_t uncompressed,
                           const std::string& block, long width = -1) {
  const std::string w = std::to_string(width < 0 ? points : width);
  std::string s = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + w +
                  "\nHEIGHT 1\nPOINTS " + std::to_string(points) + "\nDATA binary_compressed\n";
  s.append(reinterpret_cast<const char*>(&compressed), 4);
  s.append(reinterpret_cast<const char*>(&uncompressed), 4);
  return s + block;
}

TEST(CloudReaders, CompressedPcdBlocksThatAreCutOrCorruptAreNamed) {
  // Two points x y z: 24 bytes, columns x0 x1 y0 y1 z0 z1.
  const std::string columns(24, '\x01');
  const std::string block = vitruvian::testing::lzf_compress(columns);
  const auto n = static_cast<std::uint32_t>(block.size());
  ASSERT_EQ(vd::read_cloud(write("ok-c.pcd", compressed_pcd(2, n, 24, block))).size(), 2u);
  const std::string sizes_only = compressed_pcd(2, n, 24, "");
  const std::map<std::string, std::pair<std::string, std::string>> cases = {
      {"no sizes", {sizes_only.substr(0, sizes_only.size() - 2), "no binary_compressed sizes"}},
      {"cut block",
       {compressed_pcd(2, n, 24, block.substr(0, n - 1)),
        "its binary_compressed block claims " + std::to_string(n) + " bytes, the file holds " +
            std::to_string(n - 1)}},
      // A literal byte, then 3 bytes from 5 back: before the start.
      {"reference before the start",
       {compressed_pcd(2, 4, 24, std::string("\x00\x01\x20\x04", 4)),
        "corrupt binary_compressed block: LZF back reference at byte 3 points 5 bytes back"}},
      {"cut literal run",
       {compressed_pcd(2, 4, 24, std::string("\x1f\x01\x01\x01", 4)),
        "corrupt binary_compressed block: LZF literal run cut off"}},
      {"expands to less",
       {compressed_pcd(2, 21, 24, std::string("\x13") + std::string(20, '\x01')),
        "corrupt binary_compressed block: LZF data expands to 20 bytes, not 24"}},
      {"claim against the header",
       {compressed_pcd(2, n, 30, block),
        "block claiming 30 bytes uncompressed, but its 2 points of 12 bytes are 24"}},
      {"beyond the stated limit",
       {compressed_pcd(100000000, n, 24, block, 1),
        "claims 100000000 points of 12 bytes, more than the 1073741824 bytes"}},
      {"beyond what LZF can expand to",
       {compressed_pcd(1000, 4, 12000, std::string("\x00\x01\xe0\xff", 4)),
        "block of 4 bytes, which cannot expand to the 12000 it claims"}},
  };
  for (const auto& [what, c] : cases) {
    const auto path = write("bad-c.pcd", c.first);
    const std::string e = file_error([&] { vd::read_cloud(path); });
    EXPECT_THAT(e, HasSubstr(path.string())) << what;
    EXPECT_THAT(e, HasSubstr(c.second)) << what;
  }
}

TEST(CloudReaders, AsciiRowsHoldExactlyOneValuePerField) {
  const auto more =
      write("more.pcd", pcd_header("4 4 4", "F F F", "2", "ascii") + "1 2 3 4\n5 6 7\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(more); }),
              HasSubstr("point 0 has more than 3 values"));
  const auto fewer =
      write("fewer.pcd", pcd_header("4 4 4", "F F F", "2", "ascii") + "1.5 2.5\n3 4 5\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(fewer); }), HasSubstr("point 0 has 2 values"));
  const auto ok = write("ok.pcd", pcd_header("4 4 4", "F F F", "2", "ascii") + "1 2 3\n\n4 5 6\n");
  const auto cloud = vd::read_cloud(ok);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud[1].position.z(), 6.0);
}

TEST(CloudReaders, CoordinatesAndVelocitiesBeyondTheLimitAreNamed) {
  // 1e150 m passed as finite and overflowed the clustering's float distances.
  const auto far =
      write("far.pcd", pcd_header("4 4 4", "F F F", "2", "ascii") + "1 2 3\n1e150 0 1\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(far); }),
              HasSubstr("point 1 has a coordinate beyond 1e6"));
  const auto fast = write("fast.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                          "property float y\nproperty float z\nproperty double vx\n"
                          "property double vy\nproperty double vz\nend_header\n1 2 3 0 1e200 0\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(fast); }),
              HasSubstr("point 0 has a velocity beyond 1e6"));
  // NaN and inf coordinates are no measurement, as before.
  const auto gaps = write(
      "gaps.pcd", pcd_header("4 4 4", "F F F", "3", "ascii") + "nan nan nan\ninf 0 1\n1 2 3\n");
  EXPECT_EQ(vd::read_cloud(gaps).size(), 1u);
}

TEST(CloudReaders, PcdHeaderNumbersMustBeNumbers) {
  const auto path = write("word.pcd", pcd_header("4 4 4", "F F F", "two", "ascii") + "1 2 3\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(path); }), HasSubstr("WIDTH has a bad value 'two'"));
}

TEST(CloudReaders, PlyElementWithoutACountIsAnError) {
  const auto path = write("nocount.ply",
                          "ply\nformat ascii 1.0\nelement vertex\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n1 2 3\n");
  EXPECT_THAT(file_error([&] { vd::read_cloud(path); }),
              HasSubstr("element 'vertex' has no count"));
}

TEST(CloudReaders, AFolderOrADeviceIsNoCloud) {
  EXPECT_THAT(file_error([&] { vd::read_cloud("/dev/zero.pcd"); }), HasSubstr("does not exist"));
  const fs::path dir = fs::temp_directory_path() / "vitruvian_depth_readers" / "folder.pcd";
  fs::create_directories(dir);
  EXPECT_THAT(file_error([&] { vd::read_cloud(dir); }), HasSubstr("is not a regular file"));
}

TEST(PfmReader, AHeaderClaimingMoreThanTheFileIsRefusedBeforeAllocating) {
  // 20 bytes claiming 100000 x 30000 three-channel floats: 36 GB.
  const auto path = write("big.pfm", "PF\n100000 30000\n-1\n");
  EXPECT_THAT(file_error([&] { vd::read_pfm(path); }), HasSubstr("header claims 100000 x 30000"));
  const auto inf = write("inf.pfm", "Pf\n1 1\ninf\n    ");
  EXPECT_THAT(file_error([&] { vd::read_pfm(inf); }), HasSubstr("is not a PFM file"));
}

TEST(DepthPngReader, AHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  // A PNG signature and an IHDR claiming 60000 x 60000 16-bit grey pixels.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  png += std::string("\0\0\xea\x60\0\0\xea\x60\x10\0\0\0\0", 13);
  png += std::string(4, '\0');
  const auto path = write("huge.png", png);
  EXPECT_THAT(file_error([&] { vd::read_depth_png(path); }), HasSubstr("claims 3600000000 pixels"));
  EXPECT_THAT(file_error([&] { vd::read_amplitude(path); }), HasSubstr("claims 3600000000 pixels"));
}

TEST(CalibrationReaders, DeeplyNestedYamlIsRefusedBeforeOpenCvParsesIt) {
  const auto path = write("nested.yml", "%YAML:1.0\nM1: " + std::string(100000, '[') + "\n");
  EXPECT_THAT(file_error([&] { vd::StereoRig::load(path); }), HasSubstr("nests deeper than 64"));
  EXPECT_THAT(file_error([&] { vd::DepthCamera::load(path); }), HasSubstr("nests deeper than 64"));
}

TEST(CalibrationReaders, RosYamlNestedWithoutBracketsIsRefusedBeforeOpenCvParsesIt) {
  // A ROS file has no "%YAML" line: checked as the YAML OpenCV is given.
  std::string deep = "{}\ncamera_matrix:\nprojection_matrix:\nx: ";
  for (int i = 0; i < 40000; ++i) deep += "a:";
  const auto path = write("deep-ros.yaml", deep + "1\n");
  EXPECT_THAT(file_error([&] { vd::StereoRig::load_ros(path, path); }),
              HasSubstr("nests deeper than 64"));
}

TEST(CalibrationReaders, DepthAiFieldsOfTheWrongTypeAreNamed) {
  const auto path =
      write("calib.json", R"({"cameraData": [[1, {"width": "wide", "height": 800}], [2, {}]]})");
  EXPECT_THAT(file_error([&] { vd::StereoRig::load(path); }),
              HasSubstr("cameraData[left].width is not a number"));
  const auto big = write("calib-big.json", R"({"cameraData": 1e999})");
  EXPECT_THAT(file_error([&] { vd::StereoRig::load(big); }), HasSubstr("is not JSON"));
}

}  // namespace
