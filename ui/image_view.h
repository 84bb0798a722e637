// The image view: the current frame, zoomed (wheel at the cursor) and panned (middle
// drag), the wireframe overlay, a loupe, and the clicks of the calibration workflow (a
// cue to centre while aligning, correspondences for the assistant while tuning).
#pragma once

#include <imgui.h>

#include <optional>
#include <string>

#include "core/authoring/authoring_session.h"
#include "ui/view_state.h"

namespace vantage::ui {

class ImageView {
 public:
  // texture: the frame uploaded by the caller (0 in headless runs: nothing is drawn).
  void draw(AuthoringSession& session, ImTextureID texture, ViewState& view, ImVec2 pos,
            ImVec2 size);

 private:
  void drawLandmarks(const AuthoringSession& session, ImDrawList* dl, ImVec2 imageMin,
                     float scale) const;
  void drawMatches(const AuthoringSession& session, ImDrawList* dl, ImVec2 imageMin,
                   float scale) const;
  void drawTrace(const AuthoringSession& session, ImDrawList* dl, ImVec2 imageMin, float scale,
                 bool hovered) const;
  // Trace mode's clicks, double clicks and drags.
  void traceMouse(AuthoringSession& session, const Vec2& px, float scale, bool hovered);
  std::string note_;                     // why the last landmark or trace click added nothing
  std::optional<TraceVertex> dragging_;  // the traced vertex the left button holds
  void drawLoupe(const AuthoringSession& session, ImTextureID texture, const ViewState& view,
                 ImVec2 imageMin, float scale, ImVec2 mouse) const;
};

}  // namespace vantage::ui
