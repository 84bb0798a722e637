#include "ui/frame_texture.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace vantage::ui {

FrameTexture::~FrameTexture() {
  if (texture_ != 0) glDeleteTextures(1, &texture_);
}

void FrameTexture::upload(const cv::Mat& image) {
  if (image.empty()) return;
  cv::cvtColor(image, rgba_, image.channels() == 1 ? cv::COLOR_GRAY2RGBA : cv::COLOR_BGR2RGBA);
  if (texture_ == 0) {
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    // Nearest when magnified: the loupe shows real pixels for precise work.
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  if (rgba_.cols != width_ || rgba_.rows != height_) {
    width_ = rgba_.cols;
    height_ = rgba_.rows;
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width_, height_, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 rgba_.data);
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba_.data);
  }
}

ImTextureID FrameTexture::id() const {
  return texture_ == 0 ? nullptr : reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture_));
}

}  // namespace vantage::ui
