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

TEST(AtomicFile, AStreamThatFailsIsAnErrorAndLeavesNothing) {
  // A full disk shows as a stream that goes bad (here injected) or does not
  // close cleanly: the result must not appear under its final name.
  const fs::path dir = scratch("badstream");
  const fs::path path = dir / "poses.pfm";
  EXPECT_THROW(write_stream_atomically(path,
                                       [](std::ostream& out) {
                                         out << "Pf\n";
                                         out.setstate(std::ios::badbit);
                                       }),
               FileError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
}

TEST(AtomicFile, RefusesDevicesFifosFoldersInputsAndSymlinksOut) {
  const fs::path dir = scratch("refuse");
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "elsewhere");
  EXPECT_THROW(check_output_path("/dev/null"), FileError);  // a device: never replaced
  EXPECT_THROW(check_output_path(dir / "out"), FileError);  // a folder
  const fs::path input = dir / "out" / "model.toml";
  write_text_file(input, "x");
  EXPECT_NO_THROW(check_output_path(input));  // a previous result may be replaced
  EXPECT_EQ(read_text_file(input), "x");
  EXPECT_THROW(write_text_file(input, "y"), FileError);  // ... but not an input of the run
  EXPECT_EQ(read_text_file(input), "x");
  write_text_file(dir / "elsewhere" / "target.toml", "keep");
  fs::create_symlink(dir / "elsewhere" / "target.toml", dir / "out" / "link.toml");
  EXPECT_THROW(write_text_file(dir / "out" / "link.toml", "new"), FileError);
  EXPECT_EQ(read_text_file(dir / "elsewhere" / "target.toml"), "keep");
  try {
    check_output_path("/dev/null");
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("device"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, AnUnreadableFolderIsAFileError) {
  EXPECT_THROW(list_files("/nonexistent/vitruvian", {".png"}), FileError);
}

}  // namespace
}  // namespace vitruvian::io
