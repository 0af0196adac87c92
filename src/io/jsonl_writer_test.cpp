#include "io/jsonl_writer.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace vitruvian::io {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines_of(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(JsonLinesWriter, EveryRecordIsInTheFileAsSoonAsItIsWritten) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_jsonl_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "objects.jsonl";
  {
    JsonLinesWriter w(path);
    w.write(nlohmann::json{{"type", "header"}});
    w.write(nlohmann::json{{"frame", 0}});
    // Read while the writer is open (as after a SIGKILL): a valid prefix.
    const auto prefix = lines_of(path);
    ASSERT_EQ(prefix.size(), 2u);
    EXPECT_EQ(nlohmann::json::parse(prefix[1])["frame"], 0);
    w.finish({{"frames", 1}});
  }
  const auto all = lines_of(path);
  ASSERT_EQ(all.size(), 3u);
  const auto summary = nlohmann::json::parse(all[2]);
  EXPECT_EQ(summary["type"], "summary");
  EXPECT_EQ(summary["complete"], true);
  EXPECT_EQ(summary["frames"], 1);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(JsonLinesWriter, AFullDeviceOrADeviceNameIsAFileError) {
  EXPECT_THROW(JsonLinesWriter("/dev/full"), FileError);  // refused: a device
  EXPECT_THROW(JsonLinesWriter("/nonexistent/vitruvian/objects.jsonl"), FileError);
}

}  // namespace
}  // namespace vitruvian::io
