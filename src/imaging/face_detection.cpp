#include "imaging/face_detection.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "core/error.hpp"
#include "imaging/skin.hpp"

namespace vitruvian::imaging {

namespace fs = std::filesystem;

struct FaceDetector::Cascades {
  // detectMultiScale is not re-entrant on one classifier: one lock each.
  mutable cv::CascadeClassifier face, lbp, eye;
  mutable std::mutex mutex;
};

namespace {

std::string find_cascade(const std::string& dir, const std::string& sub, const std::string& name) {
  for (const fs::path& p : {fs::path(dir) / sub / name, fs::path(dir) / name})
    if (fs::is_regular_file(p)) return p.string();
  throw FileError((fs::path(dir) / sub / name).string(),
                  "cascade not found (Debian's package opencv-data supplies it: "
                  "apt-get install opencv-data; or give its folder with --cascades / "
                  "VITRUVIAN_CASCADES)");
}

void load(cv::CascadeClassifier& c, const std::string& path) {
  bool ok = false;
  try {
    ok = c.load(path);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok || c.empty()) throw FileError(path, "is not an OpenCV cascade classifier");
}

double overlap(const cv::Rect& a, const cv::Rect& b) {  // intersection over union
  const double i = (a & b).area();
  return i / (a.area() + b.area() - i);
}

}  // namespace

void FaceDetectorOptions::check() const {
  require(min_face_px >= 20 && min_face_px <= 10000, "face.min_face_px",
          "must lie in [20, 10000] px");
  require(max_face > 0 && max_face <= 1, "face.max_face", "must lie in ]0, 1]");
  require(min_skin_share > 0 && min_skin_share <= 1, "face.min_skin_share", "must lie in ]0, 1]");
  require(scale_factor > 1.0 && scale_factor <= 2.0, "face.scale_factor", "must lie in ]1, 2]");
  require(min_neighbors >= 1 && min_neighbors <= 100, "face.min_neighbors", "must lie in [1, 100]");
  require(eye_min_face_px >= 12, "face.eye_min_face_px", "must be >= 12");
}

std::string cascade_folder(const std::string& option_value) {
  if (!option_value.empty()) return option_value;
  if (const char* env = std::getenv("VITRUVIAN_CASCADES"); env && *env) return env;
  return "/usr/share/opencv4";
}

FaceDetector::FaceDetector(FaceDetectorOptions o)
    : options_((o.check(), o)), cascades_(std::make_shared<Cascades>()) {
  const std::string dir = cascade_folder(o.cascade_dir);
  load(cascades_->face, find_cascade(dir, "haarcascades", "haarcascade_frontalface_alt2.xml"));
  load(cascades_->lbp, find_cascade(dir, "lbpcascades", "lbpcascade_frontalface_improved.xml"));
  load(cascades_->eye, find_cascade(dir, "haarcascades", "haarcascade_eye.xml"));
}

std::vector<Face> FaceDetector::detect(const cv::Mat& image, cv::Rect roi, FaceSizes sizes) const {
  require(!image.empty() && (image.type() == CV_8UC3 || image.type() == CV_8UC1), "image",
          "needs an 8-bit BGR or grey image");
  const cv::Rect whole(0, 0, image.cols, image.rows);
  roi = roi.area() > 0 ? (roi & whole) : whole;
  if (roi.area() <= 0) return {};
  const int side = std::min(image.cols, image.rows);
  const int lo = std::max(options_.min_face_px, sizes.min_px);
  const int hi = std::max(
      lo + 1, sizes.max_px > 0 ? std::min(sizes.max_px, side) : int(options_.max_face * side));
  if (lo > std::min(roi.width, roi.height)) return {};  // no face that small fits
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image(roi), grey, cv::COLOR_BGR2GRAY);
  else
    grey = image(roi).clone();
  std::vector<cv::Rect> boxes, lbp;
  std::lock_guard lock(cascades_->mutex);
  cascades_->face.detectMultiScale(grey, boxes, options_.scale_factor, options_.min_neighbors, 0,
                                   cv::Size(lo, lo), cv::Size(hi, hi));
  if (boxes.empty()) {
    // The cascades normalise each window's contrast, but a face lit flat
    // against a wide bright or dark background can still hide in the grey
    // range: once more on the equalised image (OpenCV's samples equalise always).
    cv::equalizeHist(grey, grey);
    cascades_->face.detectMultiScale(grey, boxes, options_.scale_factor, options_.min_neighbors, 0,
                                     cv::Size(lo, lo), cv::Size(hi, hi));
  }
  std::vector<Face> faces;
  for (const cv::Rect& b : boxes) {
    Face f;
    f.box = b + roi.tl();
    if (b.width >= options_.eye_min_face_px) {
      // Eyes lie in the upper half, each about a fifth of the face wide.
      const cv::Rect upper(b.x, b.y + b.height / 8, b.width, b.height / 2);
      std::vector<cv::Rect> eyes;
      const int e = std::max(12, b.width / 8);
      cascades_->eye.detectMultiScale(grey(upper), eyes, 1.1, 2, 0, cv::Size(e, e),
                                      cv::Size(b.width / 2, b.width / 2));
      f.eyes = static_cast<int>(std::min<std::size_t>(eyes.size(), 2));
      f.trusted = f.eyes >= 1;
    }
    if (!f.trusted) {
      // The LBP cascade only around this face, at its size (the overlap
      // asked for rules out other places and sizes): a fraction of a search
      // of the whole image.
      const cv::Rect near =
          cv::Rect(b.x - b.width / 2, b.y - b.height / 2, 2 * b.width, 2 * b.height) &
          cv::Rect(0, 0, grey.cols, grey.rows);
      cascades_->lbp.detectMultiScale(
          grey(near), lbp, options_.scale_factor, options_.min_neighbors, 0,
          cv::Size(std::max(lo, b.width * 2 / 3), std::max(lo, b.width * 2 / 3)),
          cv::Size(b.width * 3 / 2, b.width * 3 / 2));
      for (cv::Rect l : lbp)
        f.confirmed_by_lbp = f.confirmed_by_lbp || overlap(l + near.tl(), b) > 0.4;
      f.trusted = f.confirmed_by_lbp;
    }
    if (!f.trusted && image.channels() == 3) {  // too small for eyes and LBP: skin colour
      const cv::Rect inner(f.box.x + f.box.width / 5, f.box.y + f.box.height / 5,
                           std::max(1, f.box.width * 3 / 5), std::max(1, f.box.height * 3 / 5));
      f.skin_share = double(skin_locus_pixels(image, inner).size()) / inner.area();
      f.trusted = f.skin_share >= options_.min_skin_share;
    }
    faces.push_back(f);
  }
  std::stable_sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) {
    if (a.trusted != b.trusted) return a.trusted;
    return a.box.area() > b.box.area();
  });
  return faces;
}

bool face_cascades_available(const FaceDetectorOptions& options, std::string* why) {
  try {
    const FaceDetector detector(options);
    return true;
  } catch (const FileError& e) {
    if (why) *why = e.what();
    return false;
  }
}

}  // namespace vitruvian::imaging
