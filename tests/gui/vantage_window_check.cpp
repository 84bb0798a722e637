// The Xvfb window test's helper (tests/gui/vantage_window_test.sh):
//   prepare DIR [HFOV [PROJECT]]  writes DIR/project.json + site.json: the demo (or the
//                          ready project PROJECT of projects/), sensor tilt error 0, a 60 s
//                          calibration hold; with HFOV > 0 a 640 x 480 camera of HFOV deg
//   verify DIR THETA_SV    the saved site against the truth of the same simulator (same
//                          settings and seed: same mounting): phi_SV, psi_SV within 0.1 deg,
//                          theta_SV as nudged, theta_TW by eq. (11)
//   refined DIR BOUND      the saved site was auto-refined (its method says so) and its
//                          theta_SV is within BOUND deg of the truth of the same simulator;
//                          phi_SV, psi_SV within 0.1 deg and theta_TW by eq. (11)
//   screenshot PNG         not blank, and overlay-coloured (magenta) pixels present
//   corners DIR N [ROLL PITCH AZIMUTH]  up to N strong, well spread corners of the hold's
//                          first frame, or of the view at that orientation ("x y" per line;
//                          clicks in the tool snap to them)
//   mounting DIR           the simulator's true mounting of the project's seed:
//                          "ROLL PITCH AZIMUTH THETA_TW THETA_SV PANORAMA"
//   landmarks SITE MIN     the site validates, is calibrated and has >= MIN enabled landmarks
//   track DIR BOUND IN_VIEW_BOUND  vantage-track's output: corrected p99 below the
//                          uncorrected p99 and below BOUND px over the run, and below
//                          IN_VIEW_BOUND px over the frames where a landmark was used
//   newspot DIR NAME HFOV PANORAMA  DIR/project.json and its site as the new-spot dialog
//                          writes them: they load and validate, the site is NAME with a 640 x
//                          480 camera of HFOV deg (square pixels), uncalibrated, the source
//                          the simulator on PANORAMA, no models
//   view PNG DIR READY     the screenshot shows DIR's simulator view at the hold (its first
//                          frame) where READY ("frame x y scale" of --ready-file) puts the
//                          image: grey-level correlation above 0.9
//   colour PNG DIR READY on|off  the screenshot's camera image (where READY puts DIR's
//                          camera image) has colour (on: the median spread between the
//                          channels of its pixels at least 2 levels, a quarter of them 4 or
//                          more; the demo's city is 4 and 6) or none (off: the median 0,
//                          three quarters at most 1; the overlay's lines are a few pixels)
//   sitepanel DIR HFOV MODEL PNG READY  what the Site panel saved: DIR's site is the demo's
//                          with a HFOV deg camera (the demo's vertical one), its project draws
//                          the demo's model and MODEL; PNG shows the view through the new
//                          camera (correlation above 0.9, 0.1 above the demo camera's)
//   tracechain DIR N       a chain of N connected segments of DIR's models, long and turning
//                          at each vertex, as seen in the hold's first frame: its N + 1
//                          vertices ("x y" per line, 1.5 px off: where an operator clicks)
//   outline DIR MODEL STATE [ROLL PITCH AZIMUTH]  MODEL's edges seen in the hold's first
//                          frame (or at that orientation) as an operator clicks them in Trace
//                          mode: "x y" per click (1.5 px off), a blank line after each
//                          polyline; STATE keeps what earlier views traced
//   traced DIR NAME N      what Trace mode saved: DIR/project.json lists NAME.gltf, whose
//                          first N segments run along that chain at 100 m, each corner within
//                          0.1 deg of the model's, each end within 0.1 deg of its edge
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/authoring/model_placement.h"
#include "core/authoring/project_file.h"
#include "core/authoring/project_source.h"
#include "core/sensor/panorama.h"
#include "core/sensor/sensor_calibration.h"
#include "core/sim/simulator.h"
#include "core/site/site_file.h"
#include "core/vision/wireframe.h"
#include "core/vision/wireframe_alignment.h"

using namespace vantage;
namespace fs = std::filesystem;

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  return 1;
}

int prepare(const std::string& dir, double hfovDeg = 0.0, const std::string& name = "demo") {
  const std::string folder = std::string(VANTAGE_SOURCE_DIR) + "/projects/" + name;
  const std::string demo = folder + "/project.json";
  Project project = loadProject(demo);
  for (ProjectModel& m : project.models) m.path = resolveProjectPath(demo, m.path);
  project.source.simulator.panorama = findPanorama(project.source.simulator.panorama, demo);
  project.source.simulator.tiltErrorDeg = 0.0;
  project.source.simulator.holdSec = 60.0;
  fs::copy_file(folder + "/site.json", dir + "/site.json", fs::copy_options::overwrite_existing);
  saveProject(project, dir + "/project.json");
  if (hfovDeg > 0) {
    Site site = loadSite(dir + "/site.json");
    site.camera = CameraIntrinsics::fromFov(640, 480, hfovDeg);
    saveSite(site, dir + "/site.json");
  }
  return 0;
}

int verify(const std::string& dir, double thetaSVExpectedDeg) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  if (!site.calibrationInfo.calibrated) return fail("the saved site is not calibrated");
  SimulatorOptions o = simulatorOptionsFor(project.source.simulator, projectPath, site);
  o.durationSec = 1.0;  // the mounting depends on the seed only
  const Simulator sim(o);
  const EulerZXY mount = toEuler(sim.R_VS().transpose());
  const SensorCalibration& c = site.calibration;
  const double phiErr = c.phiSVDeg - mount.rollDeg, psiErr = c.psiSVDeg - mount.pitchDeg;
  // Eq. (11): theta_TW from the true sensor output at the aligned pose and the saved theta_SV.
  const Mat3 R_ST0 = sensorReading(sim.R_VS(), sim.thetaTWDeg(), Ry(c.thetaVW0Deg));
  const double thetaTWExpected =
      SensorCalibration::fromAlignment(c.thetaVW0Deg, R_ST0, c.thetaSVDeg).thetaTWDeg;
  const double twErr = angleDiffDeg(c.thetaTWDeg, thetaTWExpected);
  std::printf(
      "saved: theta_VW0 %.3f phi_SV %.4f psi_SV %.4f theta_SV %.4f theta_TW %.4f\n"
      "truth: phi_SV %.4f psi_SV %.4f theta_SV %.4f theta_TW %.4f\n"
      "errors: phi_SV %+.4f deg, psi_SV %+.4f deg, theta_TW vs eq. (11) %+.4f deg\n",
      c.thetaVW0Deg, c.phiSVDeg, c.psiSVDeg, c.thetaSVDeg, c.thetaTWDeg, mount.rollDeg,
      mount.pitchDeg, mount.azimuthDeg, sim.thetaTWDeg(), phiErr, psiErr, twErr);
  if (std::abs(phiErr) > 0.1) return fail("phi_SV off by more than 0.1 deg");
  if (std::abs(psiErr) > 0.1) return fail("psi_SV off by more than 0.1 deg");
  if (std::abs(c.thetaSVDeg - thetaSVExpectedDeg) > 1e-6)
    return fail("theta_SV is " + std::to_string(c.thetaSVDeg) + ", expected " +
                std::to_string(thetaSVExpectedDeg));
  if (std::abs(twErr) > 0.1) return fail("theta_TW does not follow eq. (11)");
  if (std::abs(angleDiffDeg(c.thetaVW0Deg, project.source.simulator.initialAzimuthDeg)) > 1e-9)
    return fail("theta_VW0 is not the hold's azimuth");
  return 0;
}

int refined(const std::string& dir, double boundDeg) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  if (!site.calibrationInfo.calibrated) return fail("the saved site is not calibrated");
  SimulatorOptions o = simulatorOptionsFor(project.source.simulator, projectPath, site);
  o.durationSec = 1.0;  // the mounting depends on the seed only
  const Simulator sim(o);
  const EulerZXY mount = toEuler(sim.R_VS().transpose());
  const SensorCalibration& c = site.calibration;
  const Mat3 R_ST0 = sensorReading(sim.R_VS(), sim.thetaTWDeg(), Ry(c.thetaVW0Deg));
  const double thetaTWExpected =
      SensorCalibration::fromAlignment(c.thetaVW0Deg, R_ST0, c.thetaSVDeg).thetaTWDeg;
  const double svErr = c.thetaSVDeg - mount.azimuthDeg;
  std::printf(
      "saved: theta_SV %.4f (truth %.4f, error %+.4f deg, bound %.3f), phi_SV %+.4f, psi_SV "
      "%+.4f, theta_TW %+.4f off; method: %s\n",
      c.thetaSVDeg, mount.azimuthDeg, svErr, boundDeg, c.phiSVDeg - mount.rollDeg,
      c.psiSVDeg - mount.pitchDeg, angleDiffDeg(c.thetaTWDeg, thetaTWExpected),
      site.calibrationInfo.method.c_str());
  if (site.calibrationInfo.method.rfind("auto-refine", 0) != 0)
    return fail("the saved calibration was not auto-refined");
  if (std::abs(svErr) > boundDeg) return fail("theta_SV off by more than the bound");
  if (std::abs(c.phiSVDeg - mount.rollDeg) > 0.1) return fail("phi_SV off by more than 0.1 deg");
  if (std::abs(c.psiSVDeg - mount.pitchDeg) > 0.1) return fail("psi_SV off by more than 0.1 deg");
  if (std::abs(angleDiffDeg(c.thetaTWDeg, thetaTWExpected)) > 0.1)
    return fail("theta_TW does not follow eq. (11)");
  return 0;
}

int screenshot(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) return fail("cannot read " + path);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  int overlay = 0;
  for (int r = 0; r < image.rows; ++r) {
    const cv::Vec3b* row = image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < image.cols; ++c) {
      const cv::Vec3b& p = row[c];  // BGR
      if (p[2] > 150 && p[0] > 120 && p[1] < 110 && p[2] - p[1] > 80) ++overlay;
    }
  }
  std::printf("screenshot %dx%d: grey stddev %.1f, overlay-coloured pixels %d\n", image.cols,
              image.rows, stddev[1], overlay);
  if (stddev[1] < 10) return fail("the screenshot is blank");
  if (overlay < 200) return fail("no overlay in the screenshot");
  return 0;
}

Simulator projectSimulator(const std::string& dir, double durationSec) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  SimulatorOptions o = simulatorOptionsFor(project.source.simulator, projectPath, site);
  o.durationSec = durationSec;
  return Simulator(o);
}

int corners(const std::string& dir, int count, const std::optional<EulerZXY>& at = std::nullopt) {
  Simulator sim = projectSimulator(dir, 1.0);
  SourceStep step;
  if (!sim.next(step)) return fail("the simulator gave no frame");
  if (at) {
    // The panorama seen at `at` (a screenshot's state) through the site's camera.
    const std::string projectPath = dir + "/project.json";
    const Project project = loadProject(projectPath);
    const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
    const PanoramaCamera view(std::make_shared<const Panorama>(Panorama::load(
                                  findPanorama(project.source.simulator.panorama, projectPath))),
                              site.camera);
    step.image = view.render(fromEuler(at->rollDeg, at->pitchDeg, at->azimuthDeg));
  }
  // Away from the border by the template, the search window and a margin.
  constexpr int kMargin = 70;
  cv::Mat mask = cv::Mat::zeros(step.image.size(), CV_8UC1);
  mask(cv::Rect(kMargin, kMargin, step.image.cols - 2 * kMargin, step.image.rows - 2 * kMargin))
      .setTo(255);
  std::vector<cv::Point2f> found;
  cv::goodFeaturesToTrack(step.image, found, count, 0.05, 70.0, mask, 5);
  for (const cv::Point2f& c : found) std::printf("%.1f %.1f\n", c.x, c.y);
  return found.size() >= 4 ? 0 : fail("fewer than 4 corners in the hold's view");
}

// The vertices (W) of a chain of `count` connected model segments seen well in the hold's
// first frame: every vertex 40 px inside the image, every segment 40 px long or more, a turn
// of 20 deg or more at each inner vertex (a corner the snap can find). Empty when none.
std::vector<Vec3> traceChain(const std::string& dir, int count, Mat3* R_VW) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  Simulator sim = projectSimulator(dir, 1.0);
  SourceStep step;
  if (!sim.next(step) || !step.truth) return {};
  *R_VW = step.truth->R_VW.toRotationMatrix();
  const PinholeCamera camera(site.camera);
  std::vector<WireframeSegment> segments;
  for (const ProjectModel& m : project.models) {
    const Wireframe w =
        placeWireframe(loadWireframe(resolveProjectPath(projectPath, m.path)), m.placement);
    segments.insert(segments.end(), w.segments.begin(), w.segments.end());
  }
  auto seen = [&](const Vec3& pW, Vec2* px) {
    const Projection p = camera.project(*R_VW * (pW - site.viewpointW));
    *px = p.pixel;
    return p.inImage() && camera.isInside(p.pixel, 40.0);
  };
  // Depth-first over the segments, each used once, joined where ends meet (1 mm).
  std::vector<Vec3> chain;
  std::vector<char> used(segments.size(), 0);
  std::function<bool(const Vec3&)> extend = [&](const Vec3& end) {
    if (static_cast<int>(chain.size()) == count + 1) return true;
    for (size_t i = 0; i < segments.size(); ++i) {
      if (used[i]) continue;
      for (int flip = 0; flip < 2; ++flip) {
        const Vec3 a = flip ? segments[i].bW : segments[i].aW;
        const Vec3 b = flip ? segments[i].aW : segments[i].bW;
        if ((a - end).norm() > 1e-3) continue;
        Vec2 pa, pb;
        if (!seen(a, &pa) || !seen(b, &pb) || (pb - pa).norm() < 40.0) continue;
        if (chain.size() >= 2) {
          Vec2 pp;
          seen(chain[chain.size() - 2], &pp);
          const Vec2 u = (pa - pp).normalized(), v = (pb - pa).normalized();
          if (std::abs(u.x() * v.y() - u.y() * v.x()) < std::sin(20.0 * kPi / 180)) continue;
        }
        used[i] = 1;
        chain.push_back(b);
        if (extend(b)) return true;
        chain.pop_back();
        used[i] = 0;
      }
    }
    return false;
  };
  for (size_t i = 0; i < segments.size(); ++i) {
    for (const Vec3& start : {segments[i].aW, segments[i].bW}) {
      Vec2 px;
      if (!seen(start, &px)) continue;
      chain = {start};
      if (extend(start)) return chain;
    }
  }
  return {};
}

int tracechain(const std::string& dir, int count) {
  Mat3 R_VW;
  const std::vector<Vec3> chain = traceChain(dir, count, &R_VW);
  if (chain.empty()) return fail("no chain of " + std::to_string(count) + " segments in view");
  const Project project = loadProject(dir + "/project.json");
  const Site site = loadSite(resolveProjectPath(dir + "/project.json", project.sitePath));
  const PinholeCamera camera(site.camera);
  for (const Vec3& p : chain) {
    const Vec2 px = camera.project(R_VW * (p - site.viewpointW)).pixel + Vec2(1.5, -1.0);
    std::printf("%.1f %.1f\n", px.x(), px.y());
  }
  return 0;
}

// MODEL's edges as an operator traces them on the hold's first frame of DIR's project, or
// on a view at `at` (roll, pitch, azimuth: a screenshot's state): of the segments on a
// clear image edge, the part seen 30 px inside the image (40 px long or more), joined into
// polylines where segments meet at a turn of 15 deg or more (a corner the snap can find). No click
// lands within 12 px of another's (the tool would select that vertex instead): such an end is moved
// 15 px along its segment. STATE keeps the segments and clicks of earlier views ("s INDEX", "v X Y
// Z"), which are left out, and gets this view's. "x y" per click, 1.5 px off; a blank line ends
// each polyline.
int outline(const std::string& dir, const std::string& modelPath, const std::string& statePath,
            const std::optional<EulerZXY>& at) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  Simulator sim = projectSimulator(dir, 1.0);
  SourceStep step;
  if (!sim.next(step) || !step.truth) return fail("the simulator gave no frame");
  const Mat3 R_VW = at ? fromEuler(at->rollDeg, at->pitchDeg, at->azimuthDeg)
                       : Mat3(step.truth->R_VW.toRotationMatrix());
  const PinholeCamera camera(site.camera);
  std::vector<int> tracedBefore;
  std::vector<Vec3> clickedBefore;
  {
    std::ifstream in(statePath);
    std::string kind;
    while (in >> kind) {
      if (kind == "s") {
        int i = 0;
        in >> i;
        tracedBefore.push_back(i);
      } else {
        Vec3 v;
        in >> v.x() >> v.y() >> v.z();
        clickedBefore.push_back(v);
      }
    }
  }
  auto pixelOf = [&](const Vec3& pW) -> std::optional<Vec2> {
    const Projection p = camera.project(R_VW * (pW - site.viewpointW));
    if (!p.inImage() || !camera.isInside(p.pixel, 30.0)) return std::nullopt;
    return p.pixel;
  };
  // Each segment's longest run in view, and whether it reaches each end of the segment.
  struct Piece {
    Vec3 a, b;
    bool aEnd = false, bEnd = false, used = false;
    int index = 0;
  };
  std::vector<Piece> pieces;
  constexpr int kSamples = 200;
  const Wireframe model = loadWireframe(modelPath);
  // The edges an operator sees clearly in this view: where the model's segment lies within
  // 1.5 px (median) of an image edge along most of it (models/courtyard.gltf was traced by
  // hand; some of its lines are a few pixels off the panorama's edges).
  const PanoramaCamera view(std::make_shared<const Panorama>(Panorama::load(
                                findPanorama(project.source.simulator.panorama, projectPath))),
                            site.camera);
  std::map<int, std::vector<double>> offsets;
  std::map<int, int> samples;
  for (const EdgeSample& e :
       edgeSamples(model, camera, R_VW, site.viewpointW, smoothedForAlignment(view.render(R_VW)))) {
    ++samples[e.segment];
    if (e.found) offsets[e.segment].push_back(std::abs(e.offsetPx));
  }
  auto clear = [&](int index) {
    std::vector<double>& o = offsets[index];
    if (o.size() < 4 || o.size() * 4 < static_cast<size_t>(samples[index]) * 3) return false;
    std::nth_element(o.begin(), o.begin() + o.size() / 2, o.end());
    return o[o.size() / 2] <= 1.5;
  };
  for (int index = 0; index < static_cast<int>(model.segments.size()); ++index) {
    if (std::count(tracedBefore.begin(), tracedBefore.end(), index) || !clear(index)) continue;
    const WireframeSegment& s = model.segments[static_cast<size_t>(index)];
    int bestFrom = -1, bestTo = -1, from = -1;
    for (int i = 0; i <= kSamples; ++i) {
      const bool seen = pixelOf(s.aW + (s.bW - s.aW) * (double(i) / kSamples)).has_value();
      if (seen && from < 0) from = i;
      if (from >= 0 && (!seen || i == kSamples)) {
        const int to = seen ? i : i - 1;
        if (to - from > bestTo - bestFrom) bestFrom = from, bestTo = to;
        from = -1;
      }
    }
    if (bestFrom < 0) continue;
    Piece p{s.aW + (s.bW - s.aW) * (double(bestFrom) / kSamples),
            s.aW + (s.bW - s.aW) * (double(bestTo) / kSamples),
            bestFrom == 0,
            bestTo == kSamples,
            false,
            index};
    if ((*pixelOf(p.b) - *pixelOf(p.a)).norm() >= 40.0) pieces.push_back(p);
  }
  auto turnsAt = [&](const Vec3& before, const Vec3& corner, const Vec3& after) {
    const Vec2 u = (*pixelOf(corner) - *pixelOf(before)).normalized();
    const Vec2 v = (*pixelOf(after) - *pixelOf(corner)).normalized();
    return std::abs(u.x() * v.y() - u.y() * v.x()) >= std::sin(15.0 * kPi / 180);
  };
  std::vector<std::vector<Vec3>> polylines;
  std::vector<std::vector<int>> lineSegments;
  for (Piece& start : pieces) {
    if (start.used) continue;
    start.used = true;
    std::vector<Vec3> line = {start.a, start.b};
    std::vector<int> indices = {start.index};
    bool tailIsEnd = start.bEnd;
    // Onwards from the last vertex while a segment leaves it.
    while (tailIsEnd) {
      tailIsEnd = false;
      for (Piece& next : pieces) {
        if (next.used) continue;
        const bool forward = next.aEnd && (next.a - line.back()).norm() < 1e-3;
        const bool backward = next.bEnd && (next.b - line.back()).norm() < 1e-3;
        if (!forward && !backward) continue;
        const Vec3 far = forward ? next.b : next.a;
        if (!turnsAt(line[line.size() - 2], line.back(), far)) continue;
        next.used = true;
        line.push_back(far);
        indices.push_back(next.index);
        tailIsEnd = forward ? next.bEnd : next.aEnd;
        break;
      }
    }
    polylines.push_back(line);
    lineSegments.push_back(indices);
  }
  std::vector<Vec2> clicked;
  for (const Vec3& v : clickedBefore)
    if (const std::optional<Vec2> px = pixelOf(v)) clicked.push_back(*px);
  std::ofstream state(statePath, std::ios::app);
  int segments = 0;
  for (size_t l = 0; l < polylines.size(); ++l) {
    std::vector<Vec3>& line = polylines[l];
    for (size_t k : {size_t{0}, line.size() - 1}) {
      const Vec3 inward = line[k == 0 ? 1 : k - 1];
      for (const Vec2& c : clicked) {
        if ((*pixelOf(line[k]) - c).norm() >= 12.0) continue;
        const double lengthPx = (*pixelOf(inward) - *pixelOf(line[k])).norm();
        line[k] += (inward - line[k]) * (15.0 / lengthPx);
        break;
      }
    }
    if (line.size() == 2 && (*pixelOf(line[1]) - *pixelOf(line[0])).norm() < 40.0) continue;
    for (int i : lineSegments[l]) state << "s " << i << "\n";
    for (const Vec3& v : line) {
      const Vec2 px = *pixelOf(v);
      clicked.push_back(px);
      state << std::setprecision(12) << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
      std::printf("%.1f %.1f\n", px.x() + 1.5, px.y() - 1.0);
    }
    std::printf("\n");
    segments += static_cast<int>(line.size()) - 1;
  }
  std::fprintf(stderr, "%s: %d segments in %zu polylines seen in the view\n", modelPath.c_str(),
               segments, polylines.size());
  return 0;  // none in view is no failure: the test counts what was traced in all
}

int traced(const std::string& dir, const std::string& name, int count) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const Site site = loadSite(resolveProjectPath(projectPath, project.sitePath));
  bool listed = false;
  for (const ProjectModel& m : project.models) listed = listed || m.path == name + ".gltf";
  if (!listed) return fail(projectPath + " does not list " + name + ".gltf");
  // The chain as it was before the traced model was added: the project's other models.
  Mat3 R_VW;
  const std::string model = dir + "/" + name + ".gltf";
  const fs::path aside = fs::path(dir) / "traced-check";
  fs::create_directories(aside);
  Project others = project;
  others.models.clear();
  for (const ProjectModel& m : project.models)
    if (m.path != name + ".gltf") others.models.push_back(m);
  for (ProjectModel& m : others.models) m.path = resolveProjectPath(projectPath, m.path);
  others.sitePath = resolveProjectPath(projectPath, project.sitePath);
  others.source.simulator.panorama = findPanorama(project.source.simulator.panorama, projectPath);
  saveProject(others, (aside / "project.json").string());
  const std::vector<Vec3> chain = traceChain(aside.string(), count, &R_VW);
  if (chain.empty()) return fail("no chain to compare with");
  const Wireframe w = loadWireframe(model);
  std::printf("%s: %zu segments\n", model.c_str(), w.segments.size());
  if (static_cast<int>(w.segments.size()) < count)
    return fail("expected " + std::to_string(count) + " segments or more");
  const double pxPerDeg = site.camera.fx * kPi / 180;
  auto deg = [](double c) { return std::acos(std::clamp(c, -1.0, 1.0)) * 180 / kPi; };
  double worst = 0;
  for (int i = 0; i <= count; ++i) {
    const Vec3 p = i < count ? w.segments[static_cast<size_t>(i)].aW
                             : w.segments[static_cast<size_t>(count - 1)].bW;
    const Vec3 d = (p - site.viewpointW).normalized();
    if (std::abs((p - site.viewpointW).norm() - 100.0) > 1e-3)
      return fail("a vertex is not at 100 m");
    const Vec3 m = (chain[static_cast<size_t>(i)] - site.viewpointW).normalized();
    double off = 0;
    if (i > 0 && i < count) {
      off = deg(d.dot(m));  // a corner: where the two edges meet
      std::printf("corner %d: %.4f deg (%.2f px) from the model's\n", i, off, off * pxPerDeg);
    } else {
      // An end: on its edge's great circle (along it, where it was clicked).
      const Vec3 other =
          (chain[static_cast<size_t>(i == 0 ? 1 : count - 1)] - site.viewpointW).normalized();
      off = 90.0 - deg(std::abs(d.dot(m.cross(other).normalized())));
      std::printf("end %d: %.4f deg (%.2f px) off the model's edge\n", i, off, off * pxPerDeg);
    }
    worst = std::max(worst, off);
  }
  if (worst > 0.1) return fail("a traced vertex is more than 0.1 deg from the model's");
  return 0;
}

int mounting(const std::string& dir) {
  const Simulator sim = projectSimulator(dir, 1.0);
  const EulerZXY m = toEuler(sim.R_VS().transpose());
  const Project project = loadProject(dir + "/project.json");
  std::printf("%.9f %.9f %.9f %.9f %.9f %s\n", m.rollDeg, m.pitchDeg, m.azimuthDeg,
              sim.thetaTWDeg(), sim.thetaSVDeg(),
              findPanorama(project.source.simulator.panorama, dir + "/project.json").c_str());
  return 0;
}

int landmarks(const std::string& path, int minCount) {
  const std::vector<SiteProblem> problems = validateSite(path);
  for (const SiteProblem& p : problems) std::fprintf(stderr, "%s\n", p.toString().c_str());
  if (!problems.empty()) return fail(path + " does not validate");
  const Site site = loadSite(path);
  int enabled = 0;
  for (const Landmark& lm : site.landmarks) enabled += lm.enabled;
  std::printf("%s: calibrated %d, %d landmarks (%d enabled)\n", path.c_str(),
              site.calibrationInfo.calibrated, static_cast<int>(site.landmarks.size()), enabled);
  if (!site.calibrationInfo.calibrated) return fail("the exported site is not calibrated");
  if (enabled < minCount) return fail("fewer than " + std::to_string(minCount) + " landmarks");
  return 0;
}

// The p-quantile with linear interpolation between order statistics.
double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double k = p * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(k);
  return i + 1 < v.size() ? v[i] + (k - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
}

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

size_t column(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw std::runtime_error("no column " + name);
  return static_cast<size_t>(it - header.begin());
}

// The whole run (summary.json), and the frames where the matcher used a landmark (where the
// correction is measured rather than carried over from the last view of the landmarks).
int track(const std::string& dir, double boundPx, double boundInViewPx) {
  std::ifstream in(dir + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  const double corrected = s.at("corrected").at("p99_px").get<double>();
  const double uncorrected = s.at("uncorrected").at("p99_px").get<double>();
  const auto orientation = readCsv(dir + "/orientation.csv");
  const auto errors = readCsv(dir + "/errors.csv");
  const size_t used = column(orientation[0], "used");
  const size_t ec = column(errors[0], "corrected_mean_px"),
               eu = column(errors[0], "uncorrected_mean_px");
  std::vector<double> inViewC, inViewU;
  for (size_t r = 1; r < orientation.size() && r < errors.size(); ++r) {
    if (orientation[r].size() <= used || errors[r].size() <= std::max(ec, eu)) continue;
    if (orientation[r][used].empty() || std::stoi(orientation[r][used]) == 0) continue;
    if (errors[r][ec].empty() || errors[r][eu].empty()) continue;
    inViewC.push_back(std::stod(errors[r][ec]));
    inViewU.push_back(std::stod(errors[r][eu]));
  }
  const double inC = quantile(inViewC, 0.99), inU = quantile(inViewU, 0.99);
  std::printf(
      "vantage-track: %d frames, %d updates, %d landmarks; p99 of the per-frame mean error: "
      "corrected %.3f px, uncorrected %.3f px (median %.3f / %.3f px, max %.3f / %.3f px); "
      "%zu frames with a landmark used: p99 corrected %.3f px, uncorrected %.3f px\n",
      s.at("frames").get<int>(), s.at("updates").get<int>(), s.at("landmarks").get<int>(),
      corrected, uncorrected, s["corrected"]["median_px"].get<double>(),
      s["uncorrected"]["median_px"].get<double>(), s["corrected"]["max_px"].get<double>(),
      s["uncorrected"]["max_px"].get<double>(), inViewC.size(), inC, inU);
  if (!(corrected < uncorrected)) return fail("the correction does not reduce the p99 error");
  if (!(corrected < boundPx)) return fail("corrected p99 above " + std::to_string(boundPx) + " px");
  if (inViewC.size() < 100) return fail("fewer than 100 frames with a landmark used");
  if (!(inC < boundInViewPx))
    return fail("corrected p99 with landmarks in view above " + std::to_string(boundInViewPx));
  return 0;
}

int newSpot(const std::string& dir, const std::string& name, double hfovDeg,
            const std::string& panorama) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const std::string sitePath = resolveProjectPath(projectPath, project.sitePath);
  for (const SiteProblem& p : validateSite(sitePath)) return fail(sitePath + ": " + p.toString());
  const Site site = loadSite(sitePath);
  const CameraIntrinsics expected = CameraIntrinsics::fromFov(640, 480, hfovDeg);
  std::printf("%s: project '%s', site '%s', camera %dx%d fx %.3f fy %.3f (%.2f x %.2f deg), %s\n",
              dir.c_str(), project.name.c_str(), site.name.c_str(), site.camera.width,
              site.camera.height, site.camera.fx, site.camera.fy, site.camera.hfovDeg(),
              site.camera.vfovDeg(), project.source.simulator.panorama.c_str());
  if (project.name != name || site.name != name) return fail("the spot is not named " + name);
  if (site.camera.width != 640 || site.camera.height != 480 ||
      std::abs(site.camera.fx - expected.fx) > 1e-9 ||
      std::abs(site.camera.fy - expected.fy) > 1e-9)
    return fail("the site's camera is not 640x480 at the typed field of view");
  if (site.calibrationInfo.calibrated || !site.landmarks.empty())
    return fail("a new site is not calibrated and has no landmarks");
  if (project.source.kind != SourceKind::kSimulator ||
      fs::path(findPanorama(project.source.simulator.panorama, projectPath)).lexically_normal() !=
          fs::path(panorama).lexically_normal())
    return fail("the source is not the simulator on " + panorama);
  if (!project.models.empty() || !site.models.empty()) return fail("models where none was chosen");
  return 0;
}

// The grey-level correlation of the screenshot's image area (where READY puts the image)
// with a simulator's first frame, and the screenshot's grey stddev there.
struct ViewMatch {
  double zncc = 0.0, stddev = 0.0;
  size_t samples = 0;
};

std::optional<ViewMatch> matchView(const cv::Mat& shot, const std::string& readyPath,
                                   Simulator& sim) {
  std::ifstream ready(readyPath);
  double frame = 0, x0 = 0, y0 = 0, scale = 0;
  if (!(ready >> frame >> x0 >> y0 >> scale) || scale <= 0) return std::nullopt;
  SourceStep step;
  if (!sim.next(step)) return std::nullopt;
  // The frame's pixels where the view draws them, against the rendered frame itself.
  std::vector<double> a, b;
  for (int v = 0; v < step.image.rows; v += 4) {
    for (int u = 0; u < step.image.cols; u += 4) {
      const int sx = static_cast<int>(x0 + (u + 0.5) * scale),
                sy = static_cast<int>(y0 + (v + 0.5) * scale);
      if (sx < 0 || sy < 0 || sx >= shot.cols || sy >= shot.rows) continue;
      a.push_back(step.image.at<uint8_t>(v, u));
      b.push_back(shot.at<uint8_t>(sy, sx));
    }
  }
  ViewMatch m;
  m.samples = a.size();
  if (a.size() < 1000) return m;
  auto meanOf = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const double ma = meanOf(a), mb = meanOf(b);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  m.zncc = saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
  m.stddev = std::sqrt(sbb / static_cast<double>(b.size()));
  return m;
}

int view(const std::string& png, const std::string& dir, const std::string& readyPath) {
  const cv::Mat shot = cv::imread(png, cv::IMREAD_GRAYSCALE);
  if (shot.empty()) return fail("cannot read " + png);
  Simulator sim = projectSimulator(dir, 1.0);
  const std::optional<ViewMatch> m = matchView(shot, readyPath, sim);
  if (!m) return fail("cannot read " + readyPath + " or no simulated frame");
  if (m->samples < 1000) return fail("the image lies outside the screenshot");
  std::printf(
      "%s: the view's %zu samples against the simulator's frame: correlation %.3f, grey "
      "stddev %.1f\n",
      png.c_str(), m->samples, m->zncc, m->stddev);
  if (m->stddev < 10) return fail("the image view is blank");
  if (m->zncc < 0.9) return fail("the image view does not show the spot's panorama view");
  return 0;
}

int colour(const std::string& png, const std::string& dir, const std::string& readyPath,
           const std::string& expected) {
  if (expected != "on" && expected != "off") return fail("expected on or off, got " + expected);
  const cv::Mat shot = cv::imread(png, cv::IMREAD_COLOR);
  if (shot.empty()) return fail("cannot read " + png);
  std::ifstream ready(readyPath);
  double frame = 0, x0 = 0, y0 = 0, scale = 0;
  if (!(ready >> frame >> x0 >> y0 >> scale) || scale <= 0) return fail("cannot read " + readyPath);
  const CameraIntrinsics camera = projectSimulator(dir, 1.0).camera();
  // The spread max - min of the channels at image pixels where the view draws them.
  std::vector<int> spreads;
  for (int v = 0; v < camera.height; v += 4)
    for (int u = 0; u < camera.width; u += 4) {
      const int sx = static_cast<int>(x0 + (u + 0.5) * scale),
                sy = static_cast<int>(y0 + (v + 0.5) * scale);
      if (sx < 0 || sy < 0 || sx >= shot.cols || sy >= shot.rows) continue;
      const cv::Vec3b p = shot.at<cv::Vec3b>(sy, sx);
      spreads.push_back(std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}));
    }
  if (spreads.size() < 1000) return fail("the image lies outside the screenshot");
  std::sort(spreads.begin(), spreads.end());
  const int median = spreads[spreads.size() / 2];
  const int p75 = spreads[spreads.size() * 3 / 4];
  std::printf("%s: the camera image's %zu samples: channel spread median %d, 75th percentile %d\n",
              png.c_str(), spreads.size(), median, p75);
  if (expected == "on" && (median < 2 || p75 < 4)) return fail("the camera image has no colour");
  if (expected == "off" && (median > 0 || p75 > 1)) return fail("the camera image is not grey");
  return 0;
}

// What the Site panel test saved: the demo's site with a camera of HFOV deg (its height's
// field of view as the demo's), the project with the demo's model and MODEL added; and the
// screenshot PNG shows the simulator's view through the new camera, much better than
// through the demo's.
int sitePanel(const std::string& dir, double hfovDeg, const std::string& model,
              const std::string& png, const std::string& readyPath) {
  const std::string projectPath = dir + "/project.json";
  const Project project = loadProject(projectPath);
  const std::string sitePath = resolveProjectPath(projectPath, project.sitePath);
  for (const SiteProblem& p : validateSite(sitePath)) return fail(sitePath + ": " + p.toString());
  const Site site = loadSite(sitePath);
  const Site demo = loadSite(std::string(VANTAGE_SOURCE_DIR) + "/projects/demo/site.json");
  std::printf("%s: camera %dx%d fx %.3f fy %.3f (%.3f x %.3f deg); %zu models:", dir.c_str(),
              site.camera.width, site.camera.height, site.camera.fx, site.camera.fy,
              site.camera.hfovDeg(), site.camera.vfovDeg(), project.models.size());
  for (const ProjectModel& m : project.models) std::printf(" %s", m.path.c_str());
  std::printf("\n");
  if (site.camera.width != 640 || site.camera.height != 480 ||
      std::abs(site.camera.hfovDeg() - hfovDeg) > 1e-9 ||
      std::abs(site.camera.fy - demo.camera.fy) > 1e-6)
    return fail("the saved camera is not the demo's with the typed horizontal field of view");
  if (project.models.size() != 2 ||
      fs::path(resolveProjectPath(projectPath, project.models[1].path)).lexically_normal() !=
          fs::path(model).lexically_normal() ||
      !project.models[1].placement.isIdentity())
    return fail("the project does not draw the demo's model and " + model);

  const cv::Mat shot = cv::imread(png, cv::IMREAD_GRAYSCALE);
  if (shot.empty()) return fail("cannot read " + png);
  Simulator now = projectSimulator(dir, 1.0);
  SimulatorOptions o = simulatorOptionsFor(project.source.simulator, projectPath, demo);
  o.durationSec = 1.0;
  Simulator before(o);
  const std::optional<ViewMatch> a = matchView(shot, readyPath, now);
  const std::optional<ViewMatch> b = matchView(shot, readyPath, before);
  if (!a || !b || a->samples < 1000) return fail("no view to compare in " + png);
  std::printf("%s: correlation with the view through the new camera %.3f, the demo's %.3f\n",
              png.c_str(), a->zncc, b->zncc);
  if (a->zncc < 0.9 || a->zncc < b->zncc + 0.1)
    return fail("the window does not show the view through the new camera");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "prepare" && argc == 3) return prepare(argv[2]);
    if (cmd == "prepare" && argc == 4) return prepare(argv[2], std::stod(argv[3]));
    if (cmd == "prepare" && argc == 5) return prepare(argv[2], std::stod(argv[3]), argv[4]);
    if (cmd == "verify" && argc == 4) return verify(argv[2], std::stod(argv[3]));
    if (cmd == "refined" && argc == 4) return refined(argv[2], std::stod(argv[3]));
    if (cmd == "screenshot" && argc == 3) return screenshot(argv[2]);
    if (cmd == "corners" && argc == 4) return corners(argv[2], std::stoi(argv[3]));
    if (cmd == "corners" && argc == 7)
      return corners(argv[2], std::stoi(argv[3]),
                     EulerZXY{std::stod(argv[4]), std::stod(argv[5]), std::stod(argv[6])});
    if (cmd == "mounting" && argc == 3) return mounting(argv[2]);
    if (cmd == "tracechain" && argc == 4) return tracechain(argv[2], std::stoi(argv[3]));
    if (cmd == "outline" && argc == 5) return outline(argv[2], argv[3], argv[4], std::nullopt);
    if (cmd == "outline" && argc == 8)
      return outline(argv[2], argv[3], argv[4],
                     EulerZXY{std::stod(argv[5]), std::stod(argv[6]), std::stod(argv[7])});
    if (cmd == "traced" && argc == 5) return traced(argv[2], argv[3], std::stoi(argv[4]));
    if (cmd == "landmarks" && argc == 4) return landmarks(argv[2], std::stoi(argv[3]));
    if (cmd == "track" && argc == 5) return track(argv[2], std::stod(argv[3]), std::stod(argv[4]));
    if (cmd == "newspot" && argc == 6)
      return newSpot(argv[2], argv[3], std::stod(argv[4]), argv[5]);
    if (cmd == "view" && argc == 5) return view(argv[2], argv[3], argv[4]);
    if (cmd == "colour" && argc == 6) return colour(argv[2], argv[3], argv[4], argv[5]);
    if (cmd == "sitepanel" && argc == 7)
      return sitePanel(argv[2], std::stod(argv[3]), argv[4], argv[5], argv[6]);
    std::fprintf(stderr, "usage: %s prepare DIR | verify DIR THETA_SV | screenshot PNG\n", argv[0]);
    return 2;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
