// An ImGui context with no window and no GL for the views' tests: a display size and a built
// font atlas, NewFrame/Render only, keys fed as the GLFW backend feeds them (with ImGui's key
// map of the backend, so text fields take Tab, Enter and Backspace), clicks at screen
// positions.
#pragma once

#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <optional>
#include <string>
#include <vector>

#include "core/authoring/authoring_session.h"
#include "ui/keys.h"
#include "ui/vantage_ui.h"

namespace vantage::test {

class HeadlessImGui {
 public:
  HeadlessImGui() {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(1280, 800);
    io.DeltaTime = 1.0f / 60.0f;
    io.KeyMap[ImGuiKey_Tab] = ui::keys::kTab;  // as the GLFW backend maps them
    io.KeyMap[ImGuiKey_Enter] = ui::keys::kEnter;
    io.KeyMap[ImGuiKey_Escape] = ui::keys::kEscape;
    io.KeyMap[ImGuiKey_Backspace] = ui::keys::kBackspace;
    io.KeyMap[ImGuiKey_Delete] = ui::keys::kDelete;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  }
  ~HeadlessImGui() { ImGui::DestroyContext(); }

  // One frame; `key` (a GLFW code) is pressed during it when not -1, as the window's key
  // callback reports it.
  ImDrawData* frame(ui::VantageUi& ui, AuthoringSession& session, int key = -1, bool shift = false,
                    bool ctrl = false) {
    ImGuiIO& io = ImGui::GetIO();
    std::vector<ui::KeyEvent> keys;
    if (key >= 0) {
      io.KeysDown[key] = true;
      keys.push_back({key, ctrl, shift, false, false});
    }
    io.KeyShift = shift;
    io.KeyCtrl = ctrl;
    ImGui::NewFrame();
    ui.draw(session, nullptr, keys);
    ImGui::Render();
    if (key >= 0) io.KeysDown[key] = false;
    return ImGui::GetDrawData();
  }
};

// A frame with nothing held, so that the next press is a fresh one.
inline void release(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s) {
  imgui.frame(ui, s);
}

// A left click at screen position `at`: pressed during one frame, released in the next.
inline void click(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s, ImVec2 at) {
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = at;
  imgui.frame(ui, s);  // hover first
  io.MouseDown[0] = true;
  imgui.frame(ui, s);
  io.MouseDown[0] = false;
  imgui.frame(ui, s);
}

// Where the item `label` (a button's text, with no PushID around it) of window `window` is
// on screen, found as a person finds it: by moving the mouse over the window until that item
// is the one under it (ImGui 1.86 gives buttons no keyboard focus to Tab to); nullopt when
// no place in the window is over it.
inline std::optional<ImVec2> locate(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s,
                                    const char* window, const char* label) {
  ImGuiWindow* w = ImGui::FindWindowByName(window);
  if (w == nullptr) return std::nullopt;
  const ImGuiID id = ImHashStr(label, 0, w->ID);
  const ImRect r = w->Rect();
  for (float y = r.Min.y + 4.0f; y < r.Max.y; y += 6.0f)
    for (float x = r.Min.x + 4.0f; x < r.Max.x; x += 24.0f) {
      ImGui::GetIO().MousePos = ImVec2(x, y);
      imgui.frame(ui, s);
      if (ImGui::GetCurrentContext()->HoveredId == id) return ImVec2(x, y);
    }
  return std::nullopt;
}

// Text typed into the field with the keyboard focus, one character a frame.
inline void typeText(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s,
                     const std::string& text) {
  for (const char c : text) {
    ImGui::GetIO().AddInputCharacter(static_cast<unsigned char>(c));
    imgui.frame(ui, s);
  }
}

}  // namespace vantage::test
