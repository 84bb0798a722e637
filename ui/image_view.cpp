#include "ui/image_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace vantage::ui {

namespace {

ImVec2 toScreen(const Vec2& px, ImVec2 imageMin, float scale) {
  // Pixel centres at integers: pixel (0, 0) covers [-0.5, 0.5)^2.
  return ImVec2(imageMin.x + (static_cast<float>(px.x()) + 0.5f) * scale,
                imageMin.y + (static_cast<float>(px.y()) + 0.5f) * scale);
}

Vec2 toPixel(ImVec2 screen, ImVec2 imageMin, float scale) {
  return Vec2((screen.x - imageMin.x) / scale - 0.5, (screen.y - imageMin.y) / scale - 0.5);
}

void drawPolylines(ImDrawList* dl, const std::vector<Polyline2>& lines, ImVec2 imageMin,
                   float scale, ImU32 colour, float thickness) {
  std::vector<ImVec2> pts;
  for (const Polyline2& line : lines) {
    pts.clear();
    for (const Vec2& p : line.pointsPx) pts.push_back(toScreen(p, imageMin, scale));
    if (pts.size() >= 2)
      dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), colour, ImDrawFlags_None,
                      thickness);
  }
}

}  // namespace

void ImageView::draw(AuthoringSession& session, ImTextureID texture, ViewState& view, ImVec2 pos,
                     ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize |
                                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoScrollbar |
                                 ImGuiWindowFlags_NoScrollWithMouse |
                                 ImGuiWindowFlags_NoBringToFrontOnFocus;
  ImGui::Begin("Image", nullptr, flags);
  ImGui::PopStyleVar();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  ImGui::InvisibleButton("image-area", ImVec2(std::max(avail.x, 1.0f), std::max(avail.y, 1.0f)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  dl->AddRectFilled(origin, ImVec2(origin.x + avail.x, origin.y + avail.y),
                    IM_COL32(24, 24, 28, 255));

  if (!session.isOpen()) {
    ImGui::End();
    return;
  }
  const CameraIntrinsics& cam = session.site().camera;
  const float fit =
      std::min(avail.x / static_cast<float>(cam.width), avail.y / static_cast<float>(cam.height));
  ImGuiIO& io = ImGui::GetIO();

  // Zoom about the cursor: the image point under it stays put.
  if (hovered && io.MouseWheel != 0.0f) {
    const float oldScale = fit * view.zoom;
    const float newZoom = std::clamp(view.zoom * std::pow(1.2f, io.MouseWheel), 0.25f, 32.0f);
    const ImVec2 centre(origin.x + avail.x * 0.5f + view.panPx.x,
                        origin.y + avail.y * 0.5f + view.panPx.y);
    const float k = newZoom * fit / oldScale;
    view.panPx.x += (io.MousePos.x - centre.x) * (1.0f - k);
    view.panPx.y += (io.MousePos.y - centre.y) * (1.0f - k);
    view.zoom = newZoom;
  }
  const bool altDrag = io.KeyAlt && ImGui::IsMouseDragging(ImGuiMouseButton_Left);
  if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(ImGuiMouseButton_Middle) || altDrag)) {
    view.panPx.x += io.MouseDelta.x;
    view.panPx.y += io.MouseDelta.y;
  }
  // Right drag turns the simulated head (manual mode): the scene follows the mouse.
  if (ImGui::IsItemActive() && ImGui::IsMouseDragging(ImGuiMouseButton_Right)) {
    const double imagePxPerScreenPx = 1.0 / static_cast<double>(fit * view.zoom);
    session.source().dragHead(Vec2(io.MouseDelta.x, io.MouseDelta.y) * imagePxPerScreenPx);
  }

  const float scale = fit * view.zoom;
  const ImVec2 imageSize(static_cast<float>(cam.width) * scale,
                         static_cast<float>(cam.height) * scale);
  const ImVec2 imageMin(origin.x + (avail.x - imageSize.x) * 0.5f + view.panPx.x,
                        origin.y + (avail.y - imageSize.y) * 0.5f + view.panPx.y);
  const ImVec2 imageMax(imageMin.x + imageSize.x, imageMin.y + imageSize.y);
  dl->PushClipRect(origin, ImVec2(origin.x + avail.x, origin.y + avail.y), true);
  const SourceFeed& source = session.source();
  const CalibrationWorkflow& calibration = session.calibration();
  const std::string sourceError = source.error();
  if (texture != nullptr && source.hasFrame())
    dl->AddImage(texture, imageMin, imageMax);
  else
    dl->AddText(ImVec2(origin.x + 12, origin.y + 12), IM_COL32(200, 200, 200, 255),
                sourceError.empty() ? "waiting for the source..." : sourceError.c_str());
  dl->AddRect(imageMin, imageMax, IM_COL32(90, 90, 90, 255));

  view.imageMinPx = imageMin;
  view.imageScale = scale;
  const VerificationRun& verification = session.verification();
  const bool verifying = view.showVerification && verification.running();
  if (view.overlay.visible) {
    // The model beyond the image edges is not seen by the camera: clip to the image.
    dl->PushClipRect(imageMin, imageMax, true);
    if (!verifying) {
      drawPolylines(dl, calibration.overlayPolylines(), imageMin, scale,
                    overlayColour(view.overlay), view.overlay.thicknessPx);
    } else {
      // Paper Figure 6: the sensor alone (orange) against the drift-corrected orientation.
      if (const auto R = calibration.calibratedR_VW(); R && view.drawUncorrected)
        drawPolylines(dl, session.wireframes().polylinesAt(*R), imageMin, scale,
                      IM_COL32(255, 150, 0, 200), view.overlay.thicknessPx);
      if (const auto R = verification.correctedR_VW(); R && view.drawCorrected)
        drawPolylines(dl, session.wireframes().polylinesAt(*R), imageMin, scale,
                      overlayColour(view.overlay), view.overlay.thicknessPx);
    }
    dl->PopClipRect();
  }
  if (verifying)
    drawMatches(session, dl, imageMin, scale);
  else
    drawLandmarks(session, dl, imageMin, scale);
  if (session.trace().mode()) drawTrace(session, dl, imageMin, scale, hovered);

  // The image centre while aligning: the cue clicked is brought here.
  if (calibration.stage() == WorkflowStage::kAligning) {
    const ImVec2 c = toScreen(Vec2(cam.cx, cam.cy), imageMin, scale);
    dl->AddLine(ImVec2(c.x - 10, c.y), ImVec2(c.x + 10, c.y), IM_COL32(255, 255, 0, 200));
    dl->AddLine(ImVec2(c.x, c.y - 10), ImVec2(c.x, c.y + 10), IM_COL32(255, 255, 0, 200));
  }
  // The assistant's observations in this session, where each seen point is now (its ray
  // turned with the head since the click), and the vertex picked.
  const AssistantObservations& assistant = session.assistant();
  for (size_t i = 0; i < assistant.observations().size(); ++i) {
    const std::optional<Vec2> now = assistant.observationPixelNow(i);
    if (!now) continue;
    dl->AddCircle(toScreen(*now, imageMin, scale), 4.0f,
                  assistant.observations()[i].directionW ? IM_COL32(0, 255, 255, 220)
                                                         : IM_COL32(255, 200, 0, 220));
  }
  if (const std::optional<Vec2> picked = assistant.pickedVertexPixel())
    dl->AddCircle(toScreen(*picked, imageMin, scale), 7.0f, IM_COL32(0, 255, 255, 255), 0, 2.0f);
  dl->PopClipRect();

  if (session.trace().mode()) {
    traceMouse(session, toPixel(io.MousePos, imageMin, scale), scale, hovered && !io.KeyAlt);
  } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && !io.KeyAlt) {
    const Vec2 px = toPixel(io.MousePos, imageMin, scale);
    if (calibration.stage() == WorkflowStage::kAligning) {
      session.calibration().centreCueAt(px);
    } else if (session.landmarks().mode()) {
      const Status clicked = session.landmarks().click(px, 8.0 / scale);  // 8 screen px
      note_ = clicked ? "" : clicked.why();
    } else {
      session.assistant().click(px, /*landmarkPoint=*/io.KeyShift);
    }
  }
  if (!note_.empty()) {
    ImGui::SetCursorScreenPos(ImVec2(origin.x + 8, origin.y + 8));
    ImGui::TextColored(ImVec4(1, 0.6f, 0.2f, 1), "%s", note_.c_str());
  }
  if (hovered && view.loupe) drawLoupe(session, texture, view, imageMin, scale, io.MousePos);
  if (hovered) {
    const Vec2 px = toPixel(io.MousePos, imageMin, scale);
    ImGui::SetCursorScreenPos(ImVec2(origin.x + 8, origin.y + avail.y - 22));
    ImGui::Text("px %.1f, %.1f   zoom %.2fx", px.x(), px.y(), view.zoom * fit);
  }
  ImGui::End();
}

void ImageView::traceMouse(AuthoringSession& session, const Vec2& px, float scale, bool hovered) {
  TraceEditor& trace = session.trace();
  if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragging_.reset();
  if (dragging_ && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 2.0f)) {
    const Status moved = trace.moveVertex(*dragging_, px);
    note_ = moved ? "" : moved.why();
    return;
  }
  if (!hovered) return;
  if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
    // The first click of the two added the vertex; the second ends the polyline there.
    if (trace.state().open >= 0) (void)trace.endPolyline();
    return;
  }
  if (!ImGui::IsMouseClicked(ImGuiMouseButton_Left)) return;
  if (const std::optional<TraceVertex> near = trace.vertexNear(px, 6.0 / scale)) {
    trace.select(near);  // 6 screen px: select it, and a drag moves it
    dragging_ = near;
    note_.clear();
    return;
  }
  const Status clicked = trace.click(px);
  note_ = clicked ? "" : clicked.why();
}

void ImageView::drawTrace(const AuthoringSession& session, ImDrawList* dl, ImVec2 imageMin,
                          float scale, bool hovered) const {
  const TraceEditor& trace = session.trace();
  const Result<Mat3> R = trace.viewR_VW();
  if (!R) return;
  auto line = [&](const std::vector<Vec2>& px, ImU32 colour, float thickness) {
    std::vector<ImVec2> pts;
    for (const Vec2& p : px) pts.push_back(toScreen(p, imageMin, scale));
    if (pts.size() >= 2)
      dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), colour, ImDrawFlags_None,
                      thickness);
  };
  // As clicked (thin white), then as snapped: green where fitted, red where not, with why.
  const std::vector<TraceSegmentDrawing> segments = trace.drawingAt(*R);
  for (const TraceSegmentDrawing& s : segments)
    line(s.tracedPx, IM_COL32(255, 255, 255, 140), 1.0f);
  for (const TraceSegmentDrawing& s : segments) {
    line(s.snappedPx, s.fitted ? IM_COL32(0, 255, 90, 255) : IM_COL32(255, 60, 60, 255), 2.0f);
    if (!s.fitted && !s.tracedPx.empty()) {
      const ImVec2 mid = toScreen(s.tracedPx[s.tracedPx.size() / 2], imageMin, scale);
      dl->AddText(ImVec2(mid.x + 6, mid.y + 2), IM_COL32(255, 90, 90, 255), s.why.c_str());
    }
  }
  const TraceState& state = trace.state();
  const std::optional<TraceVertex> selected = trace.selected();
  for (size_t p = 0; p < state.polylines.size(); ++p) {
    for (size_t i = 0; i < state.polylines[p].verticesW.size(); ++i) {
      const TraceVertex v{static_cast<int>(p), static_cast<int>(i)};
      const std::optional<Vec2> px = trace.vertexPixel(v, *R);
      if (!px) continue;
      const ImVec2 c = toScreen(*px, imageMin, scale);
      const bool isSelected = selected == v;
      const float h = isSelected ? 5.0f : 3.0f;
      dl->AddRect(ImVec2(c.x - h, c.y - h), ImVec2(c.x + h, c.y + h),
                  isSelected ? IM_COL32(255, 230, 0, 255) : IM_COL32(0, 220, 255, 255), 0.0f, 0,
                  isSelected ? 2.0f : 1.0f);
    }
  }
  // The segment the next click makes, from the open polyline's last vertex to the cursor.
  if (hovered && state.open >= 0 && static_cast<size_t>(state.open) < state.polylines.size()) {
    const int last =
        static_cast<int>(state.polylines[static_cast<size_t>(state.open)].verticesW.size()) - 1;
    if (const std::optional<Vec2> px = trace.vertexPixel({state.open, last}, *R))
      dl->AddLine(toScreen(*px, imageMin, scale), ImGui::GetIO().MousePos,
                  IM_COL32(0, 220, 255, 160), 1.0f);
  }
}

void ImageView::drawLandmarks(const AuthoringSession& session, ImDrawList* dl, ImVec2 imageMin,
                              float scale) const {
  const LandmarkEditor& landmarks = session.landmarks();
  const float half = 0.5f * static_cast<float>(session.site().matcher.templateSizePx) * scale;
  for (const Landmark& lm : session.site().landmarks) {
    const std::optional<Vec2> p = landmarks.pixelOf(lm.id);
    if (!p) continue;
    const ImVec2 c = toScreen(*p, imageMin, scale);
    const bool selected = landmarks.selected() == lm.id;
    const ImU32 colour = !lm.enabled ? IM_COL32(150, 150, 150, 200)
                         : selected  ? IM_COL32(255, 230, 0, 255)
                                     : IM_COL32(0, 255, 120, 230);
    dl->AddLine(ImVec2(c.x - 5, c.y), ImVec2(c.x + 5, c.y), colour);
    dl->AddLine(ImVec2(c.x, c.y - 5), ImVec2(c.x, c.y + 5), colour);
    if (landmarks.mode() || selected)
      dl->AddRect(ImVec2(c.x - half, c.y - half), ImVec2(c.x + half, c.y + half), colour, 0.0f, 0,
                  selected ? 2.0f : 1.0f);
    dl->AddText(ImVec2(c.x + 6, c.y + 4), colour, lm.label.c_str());
  }
  int n = 0;
  for (const LandmarkCandidate& cand : landmarks.suggestions()) {
    const ImVec2 c = toScreen(cand.pixel, imageMin, scale);
    dl->AddCircle(c, 9.0f, IM_COL32(0, 220, 255, 255), 0, 1.5f);
    char label[16];
    std::snprintf(label, sizeof label, "S%d", ++n);
    dl->AddText(ImVec2(c.x + 10, c.y - 16), IM_COL32(0, 220, 255, 255), label);
  }
}

void ImageView::drawMatches(const AuthoringSession& session, ImDrawList* dl, ImVec2 imageMin,
                            float scale) const {
  if (!session.verification().running()) return;
  const std::optional<FrameResult>& result = session.verification().live().lastResult();
  if (!result) return;
  for (const LandmarkObservation& o : result->landmarks) {
    if (!o.visible) continue;
    // The search window: the roll-removed target's corners through its image axes.
    const double w = 0.5 * o.targetSize.width, h = 0.5 * o.targetSize.height;
    ImVec2 quad[4];
    const Vec2 corners[4] = {{-w, -h}, {w, -h}, {w, h}, {-w, h}};
    for (int i = 0; i < 4; ++i)
      quad[i] = toScreen(o.predictedPx + o.axes * corners[i], imageMin, scale);
    const ImU32 colour = o.used       ? IM_COL32(0, 255, 120, 230)
                         : o.reliable ? IM_COL32(255, 80, 80, 230)
                                      : IM_COL32(160, 160, 160, 200);
    dl->AddPolyline(quad, 4, colour, ImDrawFlags_Closed, 1.0f);
    const ImVec2 p = toScreen(o.predictedPx, imageMin, scale);
    dl->AddLine(ImVec2(p.x - 5, p.y - 5), ImVec2(p.x + 5, p.y + 5), IM_COL32(255, 150, 0, 255));
    dl->AddLine(ImVec2(p.x - 5, p.y + 5), ImVec2(p.x + 5, p.y - 5), IM_COL32(255, 150, 0, 255));
    if (o.reliable) dl->AddCircle(toScreen(o.observedPx, imageMin, scale), 4.0f, colour, 0, 2.0f);
    if (const Landmark* lm = session.landmarks().find(o.id))
      dl->AddText(ImVec2(quad[1].x + 2, quad[1].y), colour, lm->label.c_str());
  }
}

void ImageView::drawLoupe(const AuthoringSession& session, ImTextureID texture,
                          const ViewState& view, ImVec2 imageMin, float scale, ImVec2 mouse) const {
  const CameraIntrinsics& cam = session.site().camera;
  constexpr float kSide = 180.0f;
  const float mag = scale * view.loupeMagnification;  // screen px per image px in the loupe
  const Vec2 centrePx = toPixel(mouse, imageMin, scale);
  const ImVec2 boxMin(mouse.x + 24, mouse.y + 24);
  const ImVec2 boxMax(boxMin.x + kSide, boxMin.y + kSide);
  // The loupe's own mapping: the pixel under the cursor at its centre.
  const ImVec2 loupeImageMin(
      boxMin.x + kSide * 0.5f - (static_cast<float>(centrePx.x()) + 0.5f) * mag,
      boxMin.y + kSide * 0.5f - (static_cast<float>(centrePx.y()) + 0.5f) * mag);
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  dl->PushClipRect(boxMin, boxMax, false);
  dl->AddRectFilled(boxMin, boxMax, IM_COL32(0, 0, 0, 255));
  if (texture != nullptr && session.source().hasFrame())
    dl->AddImage(texture, loupeImageMin,
                 ImVec2(loupeImageMin.x + static_cast<float>(cam.width) * mag,
                        loupeImageMin.y + static_cast<float>(cam.height) * mag));
  if (view.overlay.visible)
    drawPolylines(dl, session.calibration().overlayPolylines(), loupeImageMin, mag,
                  overlayColour(view.overlay), view.overlay.thicknessPx);
  const ImVec2 c(boxMin.x + kSide * 0.5f, boxMin.y + kSide * 0.5f);
  dl->AddLine(ImVec2(c.x - 8, c.y), ImVec2(c.x + 8, c.y), IM_COL32(255, 255, 0, 255));
  dl->AddLine(ImVec2(c.x, c.y - 8), ImVec2(c.x, c.y + 8), IM_COL32(255, 255, 0, 255));
  dl->AddRect(boxMin, boxMax, IM_COL32(220, 220, 220, 255));
  dl->PopClipRect();
}

}  // namespace vantage::ui
