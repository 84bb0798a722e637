// vantage: the authoring tool. A window over the core's AuthoringSession; everything it
// shows and edits is in core/ (authoring_session.h) and ui/ (the views).
//
//   vantage [FILE]                      open a project or site file (default: the demo)
//   vantage --screenshot F --frames N   render N frames once the source runs, save F, exit
//   vantage --bench-frames N            print the frame time median and p99 over N frames
//   vantage --allow-camera-pipeline P   let a project's live camera be the pipeline/URL P
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/authoring/authoring_session.h"
#include "core/math/rotation.h"
#include "core/util/message_text.h"
#include "ui/frame_texture.h"
#include "ui/landmark_thumbnails.h"
#include "ui/vantage_ui.h"

namespace {

using vantage::AuthoringSession;
using vantage::Status;

double nowSec() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// The demo project: next to the working directory, else in the source tree built from.
std::string demoProject() {
  const std::string relative = "projects/demo/project.json";
  if (std::filesystem::exists(relative)) return relative;
  return std::string(VANTAGE_SOURCE_DIR) + "/" + relative;
}

bool saveScreenshot(int width, int height, const std::string& path) {
  std::vector<unsigned char> rgba(static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  cv::Mat image(height, width, CV_8UC4, rgba.data()), bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // GL rows go bottom-up
  return cv::imwrite(path, bgr);
}

// What the window callbacks reach.
struct WindowState {
  AuthoringSession* session = nullptr;
  std::vector<vantage::ui::KeyEvent> keys;  // since the previous frame
};

// ImGui 1.86 reads the keyboard once a frame from io.KeysDown, so a press and its release
// within one frame's events (quick typing, a loaded machine, a script) never reach a text
// field: a lost Tab, Enter or Backspace. Each press the window reported is shown to ImGui as
// down for one frame, one press of a key a frame, in order. Modifiers are left to the
// backend, which reads them from the keys' state at each key event: a replayed Shift would
// turn a later Tab into Shift+Tab.
class KeyPressReplay {
 public:
  // After glfwPollEvents, before ImGui::NewFrame: `presses` are this frame's key events.
  void apply(GLFWwindow* window, const std::vector<vantage::ui::KeyEvent>& presses) {
    ImGuiIO& io = ImGui::GetIO();
    for (const KeyEvent& e : presses) {
      const bool modifier = e.key >= GLFW_KEY_LEFT_SHIFT && e.key <= GLFW_KEY_RIGHT_SUPER;
      if (!e.repeat && !e.release && !modifier && e.key >= 0 && e.key < IM_ARRAYSIZE(io.KeysDown))
        pending_.push_back(e.key);
    }
    for (const int k : shown_)  // shown last frame: up now unless really held
      if (glfwGetKey(window, k) != GLFW_PRESS) io.KeysDown[k] = false;
    std::vector<int> shown, later;
    for (const int k : pending_) {
      // A second press of a key needs a frame with it up first.
      const bool again = std::find(shown_.begin(), shown_.end(), k) != shown_.end() ||
                         std::find(shown.begin(), shown.end(), k) != shown.end();
      (again ? later : shown).push_back(k);
    }
    for (const int k : shown) io.KeysDown[k] = true;
    shown_ = std::move(shown);
    pending_ = std::move(later);
  }

 private:
  using KeyEvent = vantage::ui::KeyEvent;
  std::vector<int> pending_, shown_;
};

WindowState* stateOf(GLFWwindow* w) {
  return static_cast<WindowState*>(glfwGetWindowUserPointer(w));
}

// Beside each F12 screenshot: the shown frame, where image pixel (-0.5, -0.5) is on screen
// and the screen px per image px (as --ready-file), then, with the simulator, the frame's
// true roll, pitch and azimuth (deg): what a script needs to click on what the shot shows;
// once calibrated, the calibrated sensor's three angles after them.
// The shown frame, then where image pixel (-0.5, -0.5) is on screen and the screen px per
// image px: a script clicks at image pixels with these.
std::string viewGeometry(const vantage::AuthoringSession& session, vantage::ui::VantageUi& ui) {
  std::ostringstream out;
  out << session.source().frameIndex() << " " << ui.view().imageMinPx.x << " "
      << ui.view().imageMinPx.y << " " << ui.view().imageScale;
  return out.str();
}

void writeShotState(const vantage::AuthoringSession& session, vantage::ui::VantageUi& ui,
                    const std::string& path) {
  std::ofstream out(path);
  out << viewGeometry(session, ui);
  auto angles = [&out](const std::optional<vantage::Mat3>& R) {
    const vantage::EulerZXY e = vantage::toEuler(*R);
    out << std::setprecision(12) << " " << e.rollDeg << " " << e.pitchDeg << " " << e.azimuthDeg;
  };
  const std::optional<vantage::Mat3> truth = session.source().frameTruthR_VW();
  if (truth) angles(truth);
  if (const std::optional<vantage::Mat3> R = session.calibration().calibratedR_VW(); R && truth)
    angles(R);
  out << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vantage: the Vantage authoring tool (site calibration with a wireframe overlay)"};
  std::string file, screenshot, readyFile;
  int frames = 60, benchFrames = 0;
  app.add_option("file", file, "project (project.json) or site file; default: the demo project");
  app.add_option("--screenshot", screenshot, "save the window as PNG after --frames frames, exit");
  app.add_option("--frames", frames, "frames to render before the screenshot")
      ->check(CLI::Range(1, 100000));
  app.add_option("--bench-frames", benchFrames, "time this many frames, print median and p99")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--ready-file", readyFile,
                 "write this file once the first source frame is shown (for scripted runs)");
  std::string shotPrefix;
  app.add_option("--shot-prefix", shotPrefix,
                 "F12 saves the window as PREFIX-1.png, PREFIX-2.png... (for documentation), with "
                 "PREFIX-N.txt: the frame, where the image is drawn and, with the simulator, the "
                 "frame's true roll, pitch and azimuth");
  std::string cameraPipeline;
  app.add_option("--allow-camera-pipeline", cameraPipeline,
                 "let a live camera be this exact GStreamer pipeline or URL, which can run any "
                 "GStreamer element (a project alone never can)");
  CLI11_PARSE(app, argc, argv);
  const bool scripted = !screenshot.empty() || benchFrames > 0;

  glfwSetErrorCallback([](int code, const char* what) {
    std::fprintf(stderr, "vantage: GLFW error %d: %s\n", code, what);
  });
  if (!glfwInit()) {
    std::fprintf(stderr,
                 "vantage: cannot start the window system (no display? DISPLAY=%s). Run it "
                 "under X11, or headless with xvfb-run -a -s \"-screen 0 1280x800x24\".\n",
                 std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "(unset)");
    return 2;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GL_TRUE);
  GLFWwindow* window = glfwCreateWindow(1280, 800, "Vantage", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "vantage: cannot open a window with OpenGL 3.3 core (no display?)\n");
    glfwTerminate();
    return 2;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(benchFrames > 0 ? 0 : 1);

  vantage::AuthoringSessionOptions sessionOptions;
  sessionOptions.allowedCameraPipeline = cameraPipeline;
  AuthoringSession session(sessionOptions);
  WindowState state{&session, {}};
  glfwSetWindowUserPointer(window, &state);
  // Own callbacks first, so that ImGui's backend chains to them (platform notes).
  glfwSetDropCallback(window, [](GLFWwindow* w, int count, const char** paths) {
    if (count > 0) stateOf(w)->session->unsavedWork().requestOpen(paths[0]);
  });
  glfwSetWindowCloseCallback(window, [](GLFWwindow* w) {
    glfwSetWindowShouldClose(w, GLFW_FALSE);  // asked first when there is unsaved work
    stateOf(w)->session->unsavedWork().requestQuit();
  });
  glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (key < 0) return;
    stateOf(w)->keys.push_back({key, (mods & GLFW_MOD_CONTROL) != 0, (mods & GLFW_MOD_SHIFT) != 0,
                                (mods & GLFW_MOD_ALT) != 0, action == GLFW_REPEAT,
                                action == GLFW_RELEASE, glfwGetTime()});
  });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; scripted clicks rely on it
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  if (const Status opened = session.open(file.empty() ? demoProject() : file); !opened) {
    std::fprintf(stderr, "vantage: %s\n", vantage::terminalSafe(opened.why()).c_str());
    if (scripted) return 1;
    if (!session.newSpotOffer()) session.messages().report(opened.why());  // else: offered
  }

  vantage::ui::VantageUi ui;
  vantage::ui::FrameTexture texture;
  vantage::ui::LandmarkThumbnails thumbnails;
  uint64_t uploaded = 0;
  bool uploadedColour = true;  // whether the upload was the colour frame (View > Colour image)
  std::string title;
  int framesShown = 0;                // since the first source frame
  std::vector<double> frameMs, uiMs;  // whole frame; session, frame upload, panels
  const double startSec = nowSec();
  int exitCode = 0;
  bool readyWritten = false;
  int shotsTaken = 0;
  KeyPressReplay keyReplay;

  while (!session.unsavedWork().quitApproved()) {
    const auto frameStart = std::chrono::steady_clock::now();
    glfwPollEvents();
    keyReplay.apply(window, state.keys);
    const auto uiStart = std::chrono::steady_clock::now();
    session.update(nowSec());
    const bool hasFrame = session.isOpen() && session.source().hasFrame();
    const bool colour = ui.view().colourImage;
    if (hasFrame && (session.source().frameSerial() != uploaded || colour != uploadedColour)) {
      texture.upload(session.source().frameForView(colour));
      uploaded = session.source().frameSerial();
      uploadedColour = colour;
    }
    if (session.title() != title) {
      title = session.title();
      glfwSetWindowTitle(window, title.c_str());
    }

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    const bool shotRequested =
        !shotPrefix.empty() && std::any_of(state.keys.begin(), state.keys.end(), [](const auto& k) {
          return k.key == GLFW_KEY_F12 && !k.repeat && !k.release;  // one shot a press
        });
    ui.draw(session, texture.id(), state.keys, &thumbnails, glfwGetTime());
    state.keys.clear();
    ImGui::Render();
    const double uiFrameMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - uiStart)
            .count();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    glViewport(0, 0, w, h);
    glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

    if (shotRequested) {
      const std::string path = shotPrefix + "-" + std::to_string(++shotsTaken) + ".png";
      if (saveScreenshot(w, h, path)) {
        std::printf("vantage: saved %s\n", path.c_str());
        writeShotState(session, ui, shotPrefix + "-" + std::to_string(shotsTaken) + ".txt");
      }
      std::fflush(stdout);
    }
    if (hasFrame) {
      ++framesShown;
      if (!readyWritten && !readyFile.empty()) {
        std::ofstream(readyFile) << viewGeometry(session, ui) << "\n";
        readyWritten = true;
      }
    }
    if (!screenshot.empty() && framesShown >= frames) {
      if (!saveScreenshot(w, h, screenshot)) {
        std::fprintf(stderr, "vantage: cannot write %s\n", screenshot.c_str());
        exitCode = 1;
      } else {
        std::printf("vantage: saved %s (%d x %d)\n", screenshot.c_str(), w, h);
      }
      break;
    }
    glfwSwapBuffers(window);
    if (benchFrames > 0 && hasFrame) {
      frameMs.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frameStart)
              .count());
      uiMs.push_back(uiFrameMs);
      if (static_cast<int>(frameMs.size()) >= benchFrames) break;
    }
    if (scripted && !hasFrame && nowSec() - startSec > 60.0) {
      std::fprintf(stderr, "vantage: the source gave no frame in 60 s: %s\n",
                   session.isOpen() ? vantage::terminalSafe(session.source().error()).c_str()
                                    : "nothing open");
      exitCode = 1;
      break;
    }
  }

  if (benchFrames > 0 && !frameMs.empty()) {
    auto quantile = [](std::vector<double> v, double q) {
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
    };
    std::printf(
        "vantage: %zu frames at 1280 x 800: frame time median %.2f ms, p99 %.2f ms (session, "
        "upload and panels: median %.2f ms, p99 %.2f ms; the rest is GL and the swap)\n",
        frameMs.size(), quantile(frameMs, 0.5), quantile(frameMs, 0.99), quantile(uiMs, 0.5),
        quantile(uiMs, 0.99));
  }

  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return exitCode;
}
