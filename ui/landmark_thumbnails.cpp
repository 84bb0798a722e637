#include "ui/landmark_thumbnails.h"

namespace vantage::ui {

ImTextureID LandmarkThumbnails::thumbnail(int landmarkId, const cv::Mat& tmpl) {
  if (tmpl.empty()) return nullptr;
  Entry& e = entries_[landmarkId];
  if (!e.texture) e.texture = std::make_unique<FrameTexture>();
  // Templates are never edited in place: a new buffer is a new template.
  if (e.data != tmpl.data) {
    e.texture->upload(tmpl);
    e.data = tmpl.data;
  }
  return e.texture->id();
}

}  // namespace vantage::ui
