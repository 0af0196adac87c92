// The bounds every reader shares (issue 19): regular files of bounded size,
// bounded nesting for OpenCV's recursive parsers, JSON errors naming the
// file, line and field, image headers checked before decoding.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "core/testing.hpp"
#include "io/atomic_file.hpp"
#include "io/cv_storage.hpp"
#include "io/frame_source.hpp"
#include "io/json_fields.hpp"
#include "io/toml_fields.hpp"

namespace vitruvian::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using vitruvian::testing::file_error;

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_io_readers";
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << text;
  return dir / name;
}

TEST(TextFiles, DevicesFifosAndFoldersAreRefusedNotReadForever) {
  EXPECT_THAT(file_error([] { read_text_file("/dev/zero"); }), HasSubstr("is not a regular file"));
  EXPECT_THAT(file_error([] { read_text_file("/dev/urandom", kMaxConfigFileBytes); }),
              HasSubstr("is not a regular file"));
  const fs::path fifo = fs::temp_directory_path() / "vitruvian_io_readers_fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THAT(file_error([&] { read_text_file(fifo); }), HasSubstr("is not a regular file"));
  fs::remove(fifo);
  EXPECT_THAT(file_error([] { read_text_file(fs::temp_directory_path()); }),
              HasSubstr("is not a regular file"));
  EXPECT_THAT(file_error([] { read_text_file("/nonexistent/x.toml"); }),
              HasSubstr("does not exist"));
}

TEST(TextFiles, SizeIsBoundedAndTheTextComesBackWhole) {
  const auto path = write("text.txt", std::string("a\0b\n", 4));
  EXPECT_EQ(read_text_file(path), std::string("a\0b\n", 4));
  EXPECT_THAT(file_error([&] { read_text_file(path, 3); }),
              HasSubstr("is larger than 3 bytes (4)"));
}

TEST(CvStorage, NestingIsBoundedBeforeOpenCvParses) {
  EXPECT_THAT(file_error([] { check_storage_nesting(std::string(65, '['), "deep.yml"); }),
              HasSubstr("deep.yml': nests deeper than 64 levels"));
  // Closings cannot hide openings that follow them.
  EXPECT_THAT(file_error([] {
                check_storage_nesting(std::string(100, ']') + std::string(65, '{'), "x.json");
              }),
              HasSubstr("nests deeper"));
  std::string xml;
  for (int i = 0; i < 65; ++i) xml += "<a>";
  EXPECT_THAT(file_error([&] { check_storage_nesting(xml, "deep.xml"); }),
              HasSubstr("nests deeper"));
  std::string flat = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  for (int i = 0; i < 200; ++i)
    flat += "<k" + std::to_string(i) + ">[1, [2]]</k" + std::to_string(i) + "><e/>\n";
  EXPECT_EQ(file_error([&] { check_storage_nesting(flat + "</opencv_storage>\n", "flat.xml"); }),
            "none");
  // A matrix claiming 10^10 elements with one value: refused before OpenCV allocates it.
  const auto big = write("big.yml",
                         "%YAML:1.0\nK: !!opencv-matrix\n  rows: 100000\n  cols: 100000\n"
                         "  dt: d\n  data: [ 1 ]\n");
  EXPECT_THAT(
      file_error([&] { read_storage(big); }),
      HasSubstr("matrix 'K' needs whole rows and cols and a data list of rows x cols values"));
  const auto no_data = write("nodata.yml",
                             "%YAML:1.0\nK: !!opencv-matrix\n  rows: 100000\n"
                             "  cols: 100000\n  dt: d\n");
  EXPECT_THAT(file_error([&] { read_storage(no_data); }), HasSubstr("matrix 'K' needs"));
  const auto ok = write("ok.yml",
                        "%YAML:1.0\nK: !!opencv-matrix\n  rows: 1\n  cols: 2\n"
                        "  dt: d\n  data: [ 1, 2 ]\n");
  EXPECT_EQ(file_error([&] { read_storage(ok); }), "none");
  // Top-level rows without cols: OpenCV asserts on the root's name (a fuzz finding).
  const auto top = write("top.yml", "%YAML:1.0\nrows: 3\n");
  EXPECT_THAT(file_error([&] { read_storage(top); }),
              HasSubstr("top.yml': matrix at the top level needs whole rows and cols"));
  const auto listed =
      write("listed.yml", "%YAML:1.0\nL:\n  - 1\n  - { rows: 2, cols: 2, dt: d, data: [ 1 ] }\n");
  EXPECT_THAT(file_error([&] { read_storage(listed); }), HasSubstr("matrix 'L'[1] needs"));
  const auto yml = write("deep.yml", "%YAML:1.0\nK: " + std::string(100000, '[') + "\n");
  EXPECT_THAT(file_error([&] { read_storage(yml); }), HasSubstr("nests deeper than 64 levels"));
}

TEST(CvStorage, YamlBlockNestingIsBoundedBeforeOpenCvParses) {
  // Block collections need no brackets: 40 000 levels of "- ", "a:" or "-"
  // overflowed the stack inside cv::FileStorage::open (a fuzz finding).
  for (const std::string& deep :
       {"M: " + repeat("- ", 40000) + "1\n", "M: " + repeat("a:", 40000) + "1\n",
        "M: " + std::string(40000, '-') + "1\n"}) {
    const auto path = write("block.yml", "%YAML:1.0\n" + deep);
    EXPECT_THAT(file_error([&] { read_storage(path); }), HasSubstr("nests deeper than 64 levels"))
        << deep.substr(0, 8);
  }
  // Levels add up over indented lines; blank, CR and comment lines hide none.
  std::string stacked = "%YAML:1.0\n";
  for (int i = 0; i < 5; ++i)
    stacked += std::string(static_cast<std::size_t>(i) * 40, ' ') + repeat("a:", 14) + "\n\r\n#\n";
  EXPECT_THAT(file_error([&] { check_storage_nesting(stacked, "stacked.yml"); }),
              HasSubstr("nests deeper"));
  // What calibrations hold passes: matrices, lists over lines, a time, comments.
  const std::string ok =
      "%YAML:1.0\n---\n# ---------------------------- -- - - --\ncalibration_time: \"Mon "
      "17:41:49\"\n"
      "K: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ -1.5e-01,\n    -2., -3. ]\n"
      "list:\n  - { a: 1, b: -2 }\n  -\n    - 3\n";
  EXPECT_EQ(file_error([&] { check_storage_nesting(ok, "ok.yml"); }), "none");
  EXPECT_EQ(file_error([&] { read_storage(write("ok-block.yml", ok)); }), "none");
}

TEST(JsonLines, ErrorsNameTheFileLineAndField) {
  const auto path = write("lines.jsonl", "{\"a\": 1}\n\n{\"a\": \"one\"}\n");
  const auto read = [&] {
    read_json_lines(
        path, [](const nlohmann::json& j, const JsonOrigin& o) { o.number(o.at(j, "a"), "a"); });
  };
  EXPECT_THAT(file_error(read), HasSubstr(path.string() + "': line 3: a is not a number"));
  // nlohmann's own exceptions become a FileError naming the line.
  const auto unchecked = [&] {
    read_json_lines(path,
                    [](const nlohmann::json& j, const JsonOrigin&) { (void)j.at("a").get<int>(); });
  };
  EXPECT_THAT(file_error(unchecked), HasSubstr("line 3: a field is missing or of the wrong type"));
  const JsonOrigin o{"f.json", 0};
  EXPECT_THAT(file_error([&] { parse_json("[1e999]", o); }),
              HasSubstr("f.json': not valid JSON (a number beyond the range of double)"));
  EXPECT_THAT(file_error([&] { o.whole(nlohmann::json(2.5), "n", 0, 9); }),
              HasSubstr("n must be a whole number in [0, 9]"));
}

TEST(TomlFields, AHugeIntegerIsOutOfRangeNamingTheKey) {
  const toml::table t = parse_toml("a = 9007199254740993\nb = 3\nc = \"x\"\n", "c.toml");
  EXPECT_THAT(file_error([&] { toml_number(*t.get("a"), "c.toml", "a"); }),
              HasSubstr("c.toml': key 'a' is out of range"));
  EXPECT_EQ(toml_number(*t.get("b"), "c.toml", "b"), 3.0);
  EXPECT_THAT(file_error([&] { toml_number(*t.get("c"), "c.toml", "c"); }),
              HasSubstr("key 'c' must be a number"));
}

TEST(Images, AHeaderClaimingTooManyPixelsIsRefusedBeforeDecoding) {
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR\0\0\xea\x60\0\0\xea\x60\x08\x02\0\0\0", 21);
  const auto path = write("huge.png", png + std::string(4, '\0'));
  EXPECT_THAT(file_error([&] { read_image(path, -1); }),
              HasSubstr(path.string() + "': claims 3600000000 pixels"));
  // The largest sizes a header can state: their product needs 64 bits unsigned.
  std::string widest = png;
  widest.replace(16, 8, std::string(8, '\xff'));
  const auto widest_path = write("widest.png", widest + std::string(4, '\0'));
  EXPECT_THAT(file_error([&] { read_image(widest_path, -1); }),
              HasSubstr("claims 18446744065119617025 pixels"));
  const auto junk = write("junk.png", "not an image");
  EXPECT_THAT(file_error([&] { read_image(junk, -1); }), HasSubstr("is not a readable image"));
}

}  // namespace
}  // namespace vitruvian::io
