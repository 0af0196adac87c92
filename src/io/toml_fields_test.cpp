#include "io/toml_fields.hpp"

#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "io/cv_storage.hpp"

namespace vitruvian::io {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TomlFields, NumbersMustBeFiniteAndWithinTheirLimit) {
  const auto t =
      parse_toml("a = inf\nb = nan\nc = 1e300\nd = 9007199254740993\ne = 2.5\n", "f.toml");
  EXPECT_NE(
      error_of([&] { toml_number(*t.get("a"), "f.toml", "a"); }).find("key 'a' must be a finite"),
      std::string::npos);
  EXPECT_NE(error_of([&] { toml_number(*t.get("b"), "f.toml", "b"); }).find("finite"),
            std::string::npos);
  EXPECT_NE(error_of([&] { toml_number(*t.get("c"), "f.toml", "c"); }).find("out of range"),
            std::string::npos);
  // An integer a double cannot hold exactly is its nearest double, no bad optional access.
  EXPECT_EQ(toml_number(*t.get("d"), "f.toml", "d", 1e17), 9007199254740992.0);
  EXPECT_EQ(toml_number(*t.get("e"), "f.toml", "e"), 2.5);
  double v = 0;
  EXPECT_NE(error_of([&] { assign_toml(*t.get("a"), &v, "f.toml", "a"); }).find("f.toml"),
            std::string::npos);
}

TEST(TomlFields, AnUnknownKeyNamesTheNearestKnownOne) {
  const std::string e = error_of([] {
    throw_unknown_key("f.toml", "filter.particle", {"filter.particles", "fps"});
  });
  EXPECT_NE(e.find("unknown key 'filter.particle' (did you mean 'filter.particles'?)"),
            std::string::npos)
      << e;
  EXPECT_EQ(error_of([] { throw_unknown_key("f.toml", "zzzz", {"filter.particles"}); }),
            "file 'f.toml': unknown key 'zzzz'");
}

TEST(CvStorage, CalibrationMatricesMustBeRealFiniteAndBounded) {
  const auto read = [](const std::string& yaml) {
    cv::FileStorage fs("%YAML:1.0\n" + yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    return read_real_matrix(fs["K"], "cam.yml", "K");
  };
  // dt: u saturates 1000 to 255 on reading: refused, not silently wrong.
  EXPECT_NE(error_of([&] {
              read("K: !!opencv-matrix\n  rows: 1\n  cols: 2\n  dt: u\n  data: [1000, 2]\n");
            }).find("floating point"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              read("K: !!opencv-matrix\n  rows: 1\n  cols: 2\n  dt: d\n  data: [1e308, 2]\n");
            }).find("'K' holds"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              read("K: !!opencv-matrix\n  rows: 1\n  cols: 2\n  dt: d\n  data: [.Nan, 2]\n");
            }).find("finite"),
            std::string::npos);
  const cv::Mat ok = read("K: !!opencv-matrix\n  rows: 1\n  cols: 2\n  dt: f\n  data: [500, 2]\n");
  EXPECT_EQ(ok.type(), CV_64F);
  EXPECT_EQ(ok.at<double>(0), 500.0);
}

}  // namespace
}  // namespace vitruvian::io
