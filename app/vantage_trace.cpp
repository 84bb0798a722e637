// vantage-trace: building wireframes traced on the panorama of a viewing spot
// (docs/tracing-models.md). A trace file holds polylines of panorama pixels along building
// edges, each with an assumed distance; `refine` snaps them to the panorama's edges,
// `build` turns them into a glTF model, `check` measures how well the model sits on the
// edges of views rendered from the panorama, `export` writes crops to look at while tracing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/sensor/panorama.h"
#include "core/util/atomic_file.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/message_text.h"
#include "core/vision/great_circle_edge.h"
#include "core/vision/traced_wireframe.h"
#include "core/vision/wireframe.h"
#include "core/vision/wireframe_alignment.h"

using namespace vantage;
using nlohmann::json;

namespace {

struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TracedPolyline {
  std::string label;
  double distanceM = 100.0;
  std::vector<Vec2> pointsPx;         // as traced by hand
  std::vector<Vec2> refinedPointsPx;  // after `refine`; empty before
};

struct Trace {
  std::string name;
  int panoramaWidth = 0, panoramaHeight = 0;
  json document;  // the whole file, so that fields the tool does not know survive
  std::vector<TracedPolyline> polylines;
};

std::vector<Vec2> readPoints(const json& j, const std::string& where) {
  if (!j.is_array()) throw CliError(where + ": expected an array of [u, v] pairs");
  std::vector<Vec2> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const auto& p = j[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
      throw CliError(where + "/" + std::to_string(i) + ": expected [u, v]");
    }
    out.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return out;
}

Trace loadTrace(const std::string& path) {
  std::string text;
  try {
    text = readFileBounded(path, size_t{64} << 20);
  } catch (const FileReadError& e) {
    throw CliError(e.what());
  }
  Trace t;
  JsonProblem problem;
  std::optional<json> doc = parseJsonBounded(text, JsonLimits{}, &problem);
  if (!doc)
    throw CliError(path + ": " + problem.pointer + (problem.pointer.empty() ? "" : ": ") +
                   problem.message);
  t.document = std::move(*doc);
  const json& d = t.document;
  try {
    t.name = d.value("name", "model");
    t.panoramaWidth = d.at("panorama").at("width").get<int>();
    t.panoramaHeight = d.at("panorama").at("height").get<int>();
    if (t.panoramaWidth <= 0 || t.panoramaHeight * 2 != t.panoramaWidth) {
      throw CliError(path + ": /panorama: width must be twice the height");
    }
    const json& lines = d.at("polylines");
    for (size_t i = 0; i < lines.size(); ++i) {
      const std::string where = path + ": /polylines/" + std::to_string(i);
      TracedPolyline p;
      p.label = lines[i].value("label", "");
      p.distanceM = lines[i].at("distanceM").get<double>();
      if (!(p.distanceM > 0) || !std::isfinite(p.distanceM)) {
        throw CliError(where + "/distanceM must be positive");
      }
      p.pointsPx = readPoints(lines[i].at("points"), where + "/points");
      if (p.pointsPx.size() < 2) throw CliError(where + "/points: needs two points or more");
      if (lines[i].contains("refinedPoints")) {
        p.refinedPointsPx = readPoints(lines[i]["refinedPoints"], where + "/refinedPoints");
        if (p.refinedPointsPx.size() != p.pointsPx.size()) {
          throw CliError(where + "/refinedPoints: not as many as /points");
        }
      }
      t.polylines.push_back(std::move(p));
    }
  } catch (const json::exception& e) {
    throw CliError(path + ": " + e.what());
  }
  return t;
}

Vec3 directionOf(const Trace& t, const Vec2& px) {
  return Panorama::directionFromPixel(px, t.panoramaWidth, t.panoramaHeight);
}
Vec2 pixelOf(const Trace& t, const Vec3& d) {
  return Panorama::pixelFromDirection(d, t.panoramaWidth, t.panoramaHeight);
}

// ---------------------------------------------------------------------------------------
// refine: every traced segment is a straight building edge, so from the viewpoint it lies
// on a great circle. Edge points are found across the segment in the panorama, a great
// circle is fitted to them, and the polyline's points are moved onto the fitted circles.

int runRefine(const std::string& tracePath, const std::string& panoPath, const std::string& out,
              double searchPx) {
  Trace t = loadTrace(tracePath);
  const Panorama pano = Panorama::load(panoPath);
  if (pano.width() != t.panoramaWidth) {
    throw CliError(panoPath + " is " + std::to_string(pano.width()) + " px wide, the trace's " +
                   "panorama " + std::to_string(t.panoramaWidth));
  }
  const PanoramaSampler sampler(pano.grey());
  GreatCircleFitOptions options;
  options.searchPx = searchPx;
  std::vector<double> moves;
  for (size_t li = 0; li < t.polylines.size(); ++li) {
    TracedPolyline& p = t.polylines[li];
    std::vector<Vec3> d;
    for (const Vec2& px : p.pointsPx) d.push_back(directionOf(t, px));
    std::vector<GreatCircleFit> fits;
    for (size_t i = 0; i + 1 < d.size(); ++i) {
      fits.push_back(fitGreatCircleEdge(sampler, d[i], d[i + 1], options));
      const GreatCircleFit& f = fits.back();
      std::printf("%-28s seg %zu: %s, %d/%d edge points, rms %.2f px\n",
                  terminalSafe(p.label).c_str(), i,
                  f.ok ? "fitted" : ("NOT FITTED (kept as traced): " + f.why).c_str(), f.inliers,
                  f.tried, f.rmsPx);
    }
    const std::vector<Vec3> refined = snapPolyline(d, fits);
    json pts = json::array();
    p.refinedPointsPx.clear();
    for (size_t i = 0; i < d.size(); ++i) {
      Vec2 px = pixelOf(t, refined[i]);
      // Keep u continuous with the traced point across the seam.
      if (px.x() - p.pointsPx[i].x() > t.panoramaWidth / 2.0) px.x() -= t.panoramaWidth;
      if (p.pointsPx[i].x() - px.x() > t.panoramaWidth / 2.0) px.x() += t.panoramaWidth;
      p.refinedPointsPx.push_back(px);
      moves.push_back((px - p.pointsPx[i]).norm());
      pts.push_back({std::round(px.x() * 1000) / 1000, std::round(px.y() * 1000) / 1000});
    }
    t.document["polylines"][li]["refinedPoints"] = pts;
  }
  std::sort(moves.begin(), moves.end());
  if (!moves.empty()) {
    const double degPerPx = 360.0 / t.panoramaWidth;
    std::printf("points moved: median %.2f px (%.3f deg), max %.2f px (%.3f deg)\n",
                moves[moves.size() / 2], moves[moves.size() / 2] * degPerPx, moves.back(),
                moves.back() * degPerPx);
  }
  writeFileAtomic(out.empty() ? tracePath : out, t.document.dump(2) + "\n");
  return 0;
}

// ---------------------------------------------------------------------------------------

Wireframe buildWireframe(const Trace& t) {
  std::vector<TracedLine> lines;
  for (const auto& p : t.polylines) {
    TracedLine line;
    line.distanceM = p.distanceM;
    for (const Vec2& px : p.refinedPointsPx.empty() ? p.pointsPx : p.refinedPointsPx)
      line.directionsW.push_back(directionOf(t, px));
    lines.push_back(std::move(line));
  }
  return tracedWireframe(t.name, lines);
}

// Views spread around the horizon, with some pitch and roll.
std::vector<Mat3> checkViews(int count, double azimuthOffsetDeg, double pitchOffsetDeg) {
  std::vector<Mat3> out;
  // Pitched up: the buildings stand 5 to 35 deg above the horizon at the demo spot.
  const double pitchDeg[3] = {10.0, 4.0, 16.0};
  const double rollDeg[3] = {0.0, 7.0, -5.0};
  for (int i = 0; i < count; ++i) {
    out.push_back(fromEuler(rollDeg[i % 3], pitchDeg[i % 3] + pitchOffsetDeg,
                            -180.0 + 360.0 * i / count + azimuthOffsetDeg));
  }
  return out;
}

int runCheck(const std::string& modelPath, const std::string& panoPath, int views,
             double azimuthOffsetDeg, double pitchOffsetDeg, const std::string& saveDir) {
  const Wireframe w = loadWireframe(modelPath);
  auto pano = std::make_shared<const Panorama>(Panorama::load(panoPath));
  const PanoramaCamera renderer(pano, CameraIntrinsics::paperCamera());
  // The true orientations render the views; the model is drawn at the offset ones.
  const auto truth = checkViews(views, 0.0, 0.0);
  const auto drawn = checkViews(views, azimuthOffsetDeg, pitchOffsetDeg);
  const PinholeCamera camera(renderer.intrinsics());
  std::vector<double> all;
  int noEdge = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const cv::Mat view = renderer.render(truth[i]);
    int none = 0;
    const auto off = edgeOffsetsPx(w, camera, drawn[i], Vec3::Zero(), view, {}, &none);
    noEdge += none;
    all.insert(all.end(), off.begin(), off.end());
    if (!saveDir.empty()) {
      cv::Mat colour;
      cv::cvtColor(view, colour, cv::COLOR_GRAY2BGR);
      for (const auto& line : projectWireframe(w, camera, drawn[i], Vec3::Zero())) {
        std::vector<cv::Point> pts;
        for (const Vec2& p : line.pointsPx) pts.emplace_back(cvRound(p.x()), cvRound(p.y()));
        cv::polylines(colour, pts, false, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
      }
      cv::imwrite(saveDir + "/view" + std::to_string(i) + ".png", colour);
    }
  }
  if (all.empty()) throw CliError("no segment of the model is seen with an edge under it");
  std::sort(all.begin(), all.end());
  const double degPerPx = radToDeg(1.0 / renderer.intrinsics().fx);
  const double med = all[all.size() / 2], p90 = all[static_cast<size_t>(0.9 * (all.size() - 1))];
  std::printf(
      "%zu samples in %d views (%d without an edge): median %.2f px (%.3f deg), p90 %.2f "
      "px (%.3f deg)\n",
      all.size(), views, noEdge, med, med * degPerPx, p90, p90 * degPerPx);
  return 0;
}

// A crop of the panorama, enlarged, with a labelled pixel grid and the trace drawn on it.
int runExport(const std::string& panoPath, const std::string& out, double u0, double v0, int w,
              int h, int zoom, const std::string& tracePath, int gridPx) {
  const Panorama pano = Panorama::load(panoPath);
  cv::Mat crop(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int u = ((static_cast<int>(u0) + x) % pano.width() + pano.width()) % pano.width();
      const int v = std::clamp(static_cast<int>(v0) + y, 0, pano.height() - 1);
      crop.at<uint8_t>(y, x) = pano.grey().at<uint8_t>(v, u);
    }
  }
  cv::Mat big, colour;
  cv::resize(crop, big, cv::Size(w * zoom, h * zoom), 0, 0, cv::INTER_NEAREST);
  cv::cvtColor(big, colour, cv::COLOR_GRAY2BGR);
  auto toCrop = [&](double u, double v) {
    double du = u - u0;
    if (du < -pano.width() / 2.0) du += pano.width();
    return cv::Point2d((du + 0.5) * zoom, (v - v0 + 0.5) * zoom);
  };
  for (int g = static_cast<int>(std::ceil(u0 / gridPx)) * gridPx; g < u0 + w; g += gridPx) {
    const int x = static_cast<int>(toCrop(g, v0).x);
    cv::line(colour, {x, 0}, {x, h * zoom}, cv::Scalar(255, 128, 0), 1);
    cv::putText(colour, std::to_string(g), {x + 2, 12}, cv::FONT_HERSHEY_PLAIN, 0.9,
                cv::Scalar(255, 200, 0));
  }
  for (int g = static_cast<int>(std::ceil(v0 / gridPx)) * gridPx; g < v0 + h; g += gridPx) {
    const int y = static_cast<int>(toCrop(u0, g).y);
    cv::line(colour, {0, y}, {w * zoom, y}, cv::Scalar(255, 128, 0), 1);
    cv::putText(colour, std::to_string(g), {2, y - 2}, cv::FONT_HERSHEY_PLAIN, 0.9,
                cv::Scalar(255, 200, 0));
  }
  if (!tracePath.empty()) {
    const Trace t = loadTrace(tracePath);
    for (const auto& p : t.polylines) {
      for (int which = 0; which < 2; ++which) {
        const auto& pts = which == 0 ? p.pointsPx : p.refinedPointsPx;
        const cv::Scalar colourOf = which == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 255, 0);
        for (size_t i = 0; i + 1 < pts.size(); ++i) {
          // Along the great circle, as the model will run.
          const Vec3 a = directionOf(t, pts[i]), b = directionOf(t, pts[i + 1]);
          Vec2 prev = pts[i];
          for (int k = 1; k <= 32; ++k) {
            const Vec3 d = (a + (b - a) * (k / 32.0)).normalized();
            const Vec2 q = pixelOf(t, d);
            if (std::abs(q.x() - prev.x()) < pano.width() / 2.0) {
              cv::line(colour, toCrop(prev.x(), prev.y()), toCrop(q.x(), q.y()), colourOf, 1,
                       cv::LINE_AA);
            }
            prev = q;
          }
        }
      }
    }
  }
  if (!cv::imwrite(out, colour)) throw CliError("cannot write " + out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vantage-trace: wireframe models traced on a viewing spot's panorama"};
  app.require_subcommand(1);
  std::string trace, pano, out, model, saveDir;
  double searchPx = 3.0, azimuthOffsetDeg = 0.0, pitchOffsetDeg = 0.0, u0 = 0, v0 = 0;
  int views = 12, width = 256, height = 128, zoom = 4, gridPx = 10;

  auto* cmdRefine = app.add_subcommand("refine", "snap traced points to the panorama's edges");
  cmdRefine->add_option("trace", trace, "trace file (JSON)")->required();
  cmdRefine->add_option("--panorama", pano, "the panorama traced on")->required();
  cmdRefine->add_option("--out", out, "write here instead of over the trace file");
  cmdRefine->add_option("--search-px", searchPx, "how far across a segment to look for its edge")
      ->check(CLI::Range(0.5, 50.0));

  auto* cmdBuild = app.add_subcommand("build", "trace -> glTF wireframe");
  cmdBuild->add_option("trace", trace, "trace file (JSON)")->required();
  cmdBuild->add_option("--out", out, "glTF file to write")->required();

  auto* cmdCheck = app.add_subcommand("check", "measure the model against rendered views");
  cmdCheck->add_option("model", model, "glTF model")->required();
  cmdCheck->add_option("--panorama", pano, "the viewing spot's panorama")->required();
  cmdCheck->add_option("--views", views, "views around the horizon")->check(CLI::Range(1, 360));
  cmdCheck->add_option("--azimuth-offset-deg", azimuthOffsetDeg, "draw at a wrong azimuth");
  cmdCheck->add_option("--pitch-offset-deg", pitchOffsetDeg, "draw at a wrong pitch");
  cmdCheck->add_option("--save-views", saveDir, "write the views with the model drawn here");

  auto* cmdExport = app.add_subcommand("export", "a crop of the panorama as PNG, for tracing");
  cmdExport->add_option("panorama", pano, "panorama")->required();
  cmdExport->add_option("--out", out, "PNG to write")->required();
  // Panorama pixels: a far-off corner (1e300) would overflow the grid loop's integers.
  const CLI::Range pixelRange(-1e6, 1e6);
  cmdExport->add_option("--u0", u0, "left column")->check(pixelRange);
  cmdExport->add_option("--v0", v0, "top row")->check(pixelRange);
  cmdExport->add_option("--width", width, "columns")->check(CLI::Range(1, 8192));
  cmdExport->add_option("--height", height, "rows")->check(CLI::Range(1, 8192));
  cmdExport->add_option("--zoom", zoom, "enlargement")->check(CLI::Range(1, 32));
  cmdExport->add_option("--grid-px", gridPx, "grid spacing in panorama px")
      ->check(CLI::Range(1, 4096));
  cmdExport->add_option("--trace", trace, "draw this trace (red: traced, green: refined)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*cmdRefine) return runRefine(trace, pano, out, searchPx);
    if (*cmdBuild) {
      const Trace t = loadTrace(trace);
      const Wireframe w = buildWireframe(t);
      saveWireframeGltf(w, out);
      std::printf("%s: %zu segments from %zu polylines\n", out.c_str(), w.segments.size(),
                  t.polylines.size());
      return 0;
    }
    if (*cmdCheck) return runCheck(model, pano, views, azimuthOffsetDeg, pitchOffsetDeg, saveDir);
    if (*cmdExport) return runExport(pano, out, u0, v0, width, height, zoom, trace, gridPx);
  } catch (const std::exception& e) {
    std::cerr << "vantage-trace: " << terminalSafe(e.what()) << "\n";
    return 1;
  }
  return 0;
}
