#include "ui/landmark_thumbnails.h"

namespace vantage::ui {

ImTextureID LandmarkThumbnails::thumbnail(int landmarkId, const cv::Mat& templ) {
  if (templ.empty()) return nullptr;
  Entry& e = entries_[landmarkId];
  if (!e.texture) e.texture = std::make_unique<FrameTexture>();
  // Templates are never edited in place: a new buffer is a new template.
  if (e.data != templ.data) {
    e.texture->upload(templ);
    e.data = templ.data;
  }
  return e.texture->id();
}

}  // namespace vantage::ui
