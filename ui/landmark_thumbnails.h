// Landmark templates as small OpenGL textures for the landmark list (GL stays out of the
// panels: they ask this through ThumbnailSource).
#pragma once

#include <map>
#include <memory>

#include "ui/frame_texture.h"
#include "ui/view_state.h"

namespace vantage::ui {

class LandmarkThumbnails : public ThumbnailSource {
 public:
  // Uploads a template the first time it is seen (a recapture is a new template).
  ImTextureID thumbnail(int landmarkId, const cv::Mat& tmpl) override;

 private:
  struct Entry {
    const unsigned char* data = nullptr;  // the template uploaded
    std::unique_ptr<FrameTexture> texture;
  };
  std::map<int, Entry> entries_;
};

}  // namespace vantage::ui
