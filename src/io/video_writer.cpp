#include "io/video_writer.hpp"

#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/error.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

VideoWriter::VideoWriter(const fs::path& path, double fps, cv::Size size)
    : path_(path), size_(size) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const std::string ext = path.extension().string();
  tmp_ = path.parent_path() / ("." + path.stem().string() + ".partial" + ext);
  const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                   : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  if (size.width <= 0 || size.height <= 0)
    throw FileError(path.string(), "cannot write a video of an empty frame size");
  try {
    writer_.open(tmp_.string(), fourcc, fps > 0 ? fps : 15.0, size);
  } catch (const cv::Exception&) {
  }
  if (!writer_.isOpened()) {
    discard();
    throw FileError(path.string(), "cannot open a video writer (folder not writable, or no "
                                   "encoder for '" + ext + "')");
  }
}

VideoWriter::VideoWriter(VideoWriter&& o) noexcept
    : path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      writer_(std::move(o.writer_)),
      size_(o.size_),
      frames_(o.frames_) {
  o.tmp_.clear();
}

VideoWriter& VideoWriter::operator=(VideoWriter&& o) noexcept {
  if (this != &o) {
    discard();
    path_ = std::move(o.path_);
    tmp_ = std::move(o.tmp_);
    writer_ = std::move(o.writer_);
    size_ = o.size_;
    frames_ = o.frames_;
    o.tmp_.clear();
  }
  return *this;
}

VideoWriter::~VideoWriter() { discard(); }

void VideoWriter::discard() noexcept {
  if (tmp_.empty()) return;
  try {
    writer_.release();
  } catch (...) {
  }
  std::error_code ec;
  fs::remove(tmp_, ec);
  tmp_.clear();
}

void VideoWriter::write(const cv::Mat& frame) {
  if (!writer_.isOpened()) throw FileError(path_.string(), "the video is not open");
  if (frame.size() != size_ || frame.type() != CV_8UC3)
    throw FileError(path_.string(), "a frame of another size or type than the video's");
  writer_.write(frame);
  ++frames_;
}

void VideoWriter::commit() {
  if (tmp_.empty()) throw FileError(path_.string(), "the video is not open");
  writer_.release();
  std::error_code ec;
  if (!fs::is_regular_file(tmp_, ec) || fs::file_size(tmp_, ec) == 0) {
    discard();
    throw FileError(path_.string(), "the encoder wrote nothing (disk full?)");
  }
  fs::rename(tmp_, path_, ec);
  if (ec) {
    const std::string why = ec.message();
    discard();
    throw FileError(path_.string(), "cannot move the finished video into place: " + why);
  }
  tmp_.clear();
}

}  // namespace vitruvian::io
