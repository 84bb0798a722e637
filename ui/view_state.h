// What the views remember between frames that is not part of the document: overlay style,
// zoom and pan, which windows are open.
#pragma once

#include <imgui.h>

#include <opencv2/core.hpp>

namespace vantage::ui {

struct OverlayStyle {
  ImVec4 colour{1.0f, 0.25f, 0.9f, 1.0f};  // magenta: stands out against sky and stone
  float opacity = 0.85f;
  float thicknessPx = 1.5f;
  bool visible = true;
};

struct ViewState {
  OverlayStyle overlay;
  float zoom = 1.0f;         // 1: the image fits the view
  ImVec2 panPx{0.0f, 0.0f};  // screen offset of the image centre from the view's centre
  bool loupe = true;         // magnifier at the cursor
  // The camera image in colour when the source has it; off: the grey image the matcher sees.
  bool colourImage = true;
  float loupeMagnification = 4.0f;
  bool showHelp = false;
  bool openDialog = false;
  bool newSpotDialog = false;
  bool saveAsDialog = false;
  bool exportDialog = false;
  // The verification view: the wireframe with and without the drift correction (paper
  // Figure 6), the landmarks' search windows and matches.
  bool showVerification = false;
  // The Site panel (camera, simulator, matcher, models, viewpoint) in the side column, and
  // a request to put the keyboard in its field of view.
  bool showSite = false;
  bool focusSiteCamera = false;
  bool drawCorrected = true;
  bool drawUncorrected = true;
  float injectDriftDeg = 0.8;
  // Auto-refine (F) fits the whole mounting and theta_TW, not theta_SV alone.
  bool refineWholeMounting = false;  // "inject drift" (D): below the matcher's 1 deg jump limit
  // Where the image was drawn in the last frame (screen px of pixel (-0.5, -0.5), screen px
  // per image px): for scripted runs that click at image pixels.
  ImVec2 imageMinPx{0.0f, 0.0f};
  float imageScale = 1.0f;
  // Said in the status bar for a few seconds: why a head key did nothing.
  std::string headHint;
  double headHintUntilSec = 0.0;
};

// Thumbnails of landmark templates, provided by the window (GL textures); null headless.
class ThumbnailSource {
 public:
  virtual ~ThumbnailSource() = default;
  virtual ImTextureID thumbnail(int landmarkId, const cv::Mat& tmpl) = 0;
};

// The colour the overlay is drawn in, as ImGui packs it.
inline ImU32 overlayColour(const OverlayStyle& s) {
  ImVec4 c = s.colour;
  c.w *= s.opacity;
  return ImGui::ColorConvertFloat4ToU32(c);
}

}  // namespace vantage::ui
