// Key codes of io.KeysDown: the GLFW backend stores each key at its GLFW code (printable
// keys at their upper-case ASCII code), so panels test keys without calling GLFW.
#pragma once

namespace vantage::ui::keys {

constexpr int kSpace = 32;
constexpr int kPeriod = 46;
constexpr int k0 = 48;
constexpr int kLeftBracket = 91;
constexpr int kRightBracket = 93;
constexpr int kEscape = 256;
constexpr int kEnter = 257;
constexpr int kDelete = 261;
constexpr int kRight = 262;
constexpr int kLeft = 263;
constexpr int kDown = 264;
constexpr int kUp = 265;
constexpr int kHome = 268;
constexpr int kF1 = 290;
constexpr int letter(char c) { return c; }  // 'A'..'Z'

}  // namespace vantage::ui::keys

namespace vantage::ui {

// A key press as the window system reported it, with the modifiers held at that moment.
// Shortcuts act on these rather than on ImGui's per-frame key state, which loses a press
// and release that fall within one frame (quick typing, xdotool).
struct KeyEvent {
  int key = 0;  // a code of vantage::ui::keys
  bool ctrl = false, shift = false, alt = false;
  bool repeat = false;   // auto-repeat of a held key
  bool release = false;  // the key went up (shortcuts act on presses only)
  double tSec = 0.0;     // when, on the window system's clock (glfwGetTime)
};

}  // namespace vantage::ui
