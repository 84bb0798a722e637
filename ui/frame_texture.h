// The current frame as an OpenGL texture for the image view (the one GL user in ui/).
#pragma once

#include <imgui.h>

#include <opencv2/core.hpp>

namespace vantage::ui {

class FrameTexture {
 public:
  FrameTexture() = default;
  ~FrameTexture();
  FrameTexture(const FrameTexture&) = delete;
  FrameTexture& operator=(const FrameTexture&) = delete;

  // Uploads an 8-bit grey (or BGR) image; reallocates when the size changes.
  void upload(const cv::Mat& image);
  ImTextureID id() const;

 private:
  unsigned texture_ = 0;
  int width_ = 0, height_ = 0;
  cv::Mat rgba_;
};

}  // namespace vantage::ui
