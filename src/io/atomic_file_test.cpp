#include "io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"

namespace vitruvian::io {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vitruvian_io_test_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(AtomicFile, WritesCompleteFilesAndCreatesFolders) {
  const fs::path path = scratch("ok") / "sub" / "result.json";
  write_text_file(path, "{\"a\": 1}\n");
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(), "{\"a\": 1}\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(path.parent_path()), fs::directory_iterator()), 1);
}

TEST(AtomicFile, AFailedWriterLeavesNothingBehind) {
  const fs::path dir = scratch("fail");
  const fs::path path = dir / "result.csv";
  EXPECT_THROW(write_atomically(path,
                                [](const fs::path& tmp) {
                                  std::ofstream(tmp) << "half a row";
                                  throw std::runtime_error("interrupted");
                                }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
  EXPECT_THROW(write_atomically(path, [](const fs::path&) {}), FileError);
}

}  // namespace
}  // namespace vitruvian::io
