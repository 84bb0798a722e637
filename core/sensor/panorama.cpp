#include "core/sensor/panorama.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "core/util/bounded_file.h"
#include "core/util/image_header.h"

namespace vantage {

// Levels 1.. and the padded copies of a panorama, for its grey image and its colour (built
// only when colour is asked for). Shared by copies of a Panorama (they share level 0's pixels
// too), sized once so references into it stay valid; each entry is written once, under its
// once_flag, and read only after it.
struct Panorama::Pyramid {
  struct Stack {
    Stack(const cv::Mat& level0, int count)
        : levels(static_cast<size_t>(count)),
          paddedOnce(static_cast<size_t>(count)),
          padded(static_cast<size_t>(count)) {
      levels[0] = level0;
    }
    const cv::Mat& level(size_t k);
    const cv::Mat& paddedLevel(size_t k);
    std::once_flag levelsOnce;
    std::vector<cv::Mat> levels;
    std::vector<std::once_flag> paddedOnce;
    std::vector<cv::Mat> padded;
  };
  Pyramid(const cv::Mat& grey0, const cv::Mat& colour0, int count)
      : grey(grey0, count), colour(colour0, count) {}
  Stack grey, colour;
};

// Per-render state: the exact panorama coordinates at the coarse grid points.
struct PanoramaCamera::Grid {
  Mat3 R_WV;
  std::vector<double> u, v;  // in pixels of the sampled level, row-major like gridRays_
  // Per cell, row-major: the spacing of the exact points it is interpolated from
  // (kCellPx: its corners; 1: every pixel exact).
  std::vector<int> step;
};

namespace {

// The coarse map grid's spacing. Each kCellPx x kCellPx cell of the view is interpolated
// bilinearly from its corners, or from a finer exact grid where the map curves too much.
constexpr int kCellPx = 8;
// Budget for the interpolation error of the map, in panorama pixels. The estimate below is
// second order; the margin to the 0.02 px promise covers higher orders and float rounding.
constexpr double kMapTolerancePx = 0.004;

std::string sizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

int levelCountFor(int height) {
  int n = 1;
  for (int h = height; h > 1; h = (h + 1) / 2) ++n;
  return n;
}

// OpenCV 4.6 decodes EXR only when this is set before its first EXR read; it caches the
// setting then. An explicit setting by the user (even "0") wins.
void enableOpenExr() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0); });
}

double srgbDecode(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// An 8-bit image and its colour (empty for a grey one).
struct Decoded {
  cv::Mat grey;    // CV_8UC1
  cv::Mat colour;  // CV_8UC3 BGR or empty
};

// Linear HDR (CV_32F, 1 or 3 channels) to 8-bit sRGB grey: luminance (Rec. 709), scaled
// so its 99th percentile (nearest rank, over finite values) is 1, clipped, sRGB-encoded.
// NaN and negative values count as black, +inf as white. A 3-channel image gives colour
// too: each channel scaled by the same factor, clipped and encoded alike.
Decoded toneMapHdr(const cv::Mat& linear) {
  cv::Mat lum;
  if (linear.channels() == 3)
    cv::transform(linear, lum, cv::Matx13f(0.0722f, 0.7152f, 0.2126f));  // B, G, R
  else
    lum = linear;
  std::vector<float> finite;
  finite.reserve(lum.total());
  for (int y = 0; y < lum.rows; ++y) {
    const float* p = lum.ptr<float>(y);
    for (int x = 0; x < lum.cols; ++x)
      if (std::isfinite(p[x])) finite.push_back(std::max(p[x], 0.0f));
  }
  double scale = 0;
  if (!finite.empty()) {
    const size_t rank = static_cast<size_t>(std::ceil(0.99 * static_cast<double>(finite.size())));
    const auto nth = finite.begin() + static_cast<std::ptrdiff_t>(std::max<size_t>(rank, 1) - 1);
    std::nth_element(finite.begin(), nth, finite.end());
    double reference = *nth;
    if (reference <= 0) reference = *std::max_element(nth, finite.end());
    if (reference > 0) scale = 1.0 / reference;
  }
  // The 8-bit level of x is the number of thresholds <= x: exact rounding of the encoding.
  std::array<double, 255> thresholds;
  for (int i = 0; i < 255; ++i) thresholds[i] = srgbDecode((i + 0.5) / 255.0);
  auto encode = [&](float v) {
    const double value = v > 0 ? v * scale : 0.0;  // NaN fails v > 0
    return static_cast<uint8_t>(std::upper_bound(thresholds.begin(), thresholds.end(), value) -
                                thresholds.begin());
  };
  Decoded out;
  out.grey.create(lum.size(), CV_8UC1);
  for (int y = 0; y < lum.rows; ++y) {
    const float* p = lum.ptr<float>(y);
    uint8_t* q = out.grey.ptr<uint8_t>(y);
    for (int x = 0; x < lum.cols; ++x) q[x] = encode(p[x]);
  }
  if (linear.channels() == 3) {
    out.colour.create(linear.size(), CV_8UC3);
    for (int y = 0; y < linear.rows; ++y) {
      const float* p = linear.ptr<float>(y);
      uint8_t* q = out.colour.ptr<uint8_t>(y);
      for (int x = 0; x < 3 * linear.cols; ++x) q[x] = encode(p[x]);
    }
  }
  return out;
}

// Any supported image to 8-bit grey and colour, in buffers of their own.
Decoded decode(const cv::Mat& image, const std::string& name) {
  cv::Mat colour;
  switch (image.channels()) {
    case 1:
      colour = image;
      break;
    case 2:  // grey + alpha
      cv::extractChannel(image, colour, 0);
      break;
    case 3:
      colour = image;
      break;
    case 4:
      cv::cvtColor(image, colour, cv::COLOR_BGRA2BGR);
      break;
    default:
      throw PanoramaError(name + ": unsupported image with " + std::to_string(image.channels()) +
                          " channels (expected 1, 3 or 4)");
  }
  Decoded out;
  switch (image.depth()) {
    case CV_8U:
    case CV_16U:
      if (colour.channels() == 3) {
        cv::cvtColor(colour, out.grey, cv::COLOR_BGR2GRAY);
        colour.convertTo(out.colour, CV_8U, colour.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
      } else {
        out.grey = colour.clone();
      }
      if (out.grey.depth() == CV_16U) out.grey.convertTo(out.grey, CV_8U, 1.0 / 257.0);
      return out;
    case CV_32F:
      return toneMapHdr(colour);
    default:
      throw PanoramaError(name + ": unsupported pixel depth (expected 8- or 16-bit integer or " +
                          "32-bit float)");
  }
}

// Area-averaged pyramid: each level has ceil(h/2) rows and twice as many columns. The
// averaging boxes (2x2 for even sizes, fractional for odd ones) tile each row exactly, so
// no box straddles the azimuth seam and wrap-around needs no special case; tiling boxes
// also keep the mean. Level 1 comes straight from the 8-bit level 0, the rest from float
// levels, so each level is rounded once from exact averages of level 1 (no float copy of
// the largest level is needed).
void buildLevels(std::vector<cv::Mat>& levels) {
  cv::Mat previous;
  for (size_t k = 1; k < levels.size(); ++k) {
    const cv::Mat& source = k == 1 ? levels[0] : previous;
    const int rows = (source.rows + 1) / 2;
    cv::Mat next;
    cv::resize(source, next, cv::Size(2 * rows, rows), 0, 0, cv::INTER_AREA);
    if (k == 1) {
      levels[1] = next;
      next.convertTo(previous, CV_32F);
    } else {
      next.convertTo(levels[k], CV_8U);
      previous = next;
    }
  }
}

// d, a difference of two values in [-0.5, period - 0.5), wrapped to [-period/2, period/2].
double wrapSigned(double d, double period) {
  if (d > 0.5 * period) return d - period;
  if (d < -0.5 * period) return d + period;
  return d;
}

// atan(n / d) for 0 <= n <= d, d > 0: Cephes' range reduction and degree 4/5 rational
// approximation (S. L. Moshier), within a few ulp of std::atan and several times faster
// than std::atan2 (two divisions).
double atanRatio(double n, double d) {
  double base = 0, x;
  if (n > 0.66 * d) {
    base = kPi / 4;
    x = (n - d) / (n + d);
  } else {
    x = n / d;
  }
  const double z = x * x;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                     7.500855792314704667340e1) *
                        z -
                    1.228866684490136173410e2) *
                       z -
                   6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                     4.328810604912902668951e2) *
                        z +
                    4.853903996359136964868e2) *
                       z +
                   1.945506571482613964425e2;
  return base + (x + x * z * (p / q));
}

// std::atan2 to a few ulp, including the signs of zeros; NaN in, NaN out.
double fastAtan2(double y, double x) {
  const double ay = std::abs(y), ax = std::abs(x);
  double a;
  if (ax >= ay)
    a = ax > 0 ? atanRatio(ay, ax) : 0.0;
  else
    a = kPi / 2 - atanRatio(ax, ay);
  if (std::signbit(x)) a = kPi - a;
  return std::copysign(a, y);
}

// Panorama::pixelFromDirection with fastAtan2, for the renderer's inner loops.
Vec2 panoramaPixel(const Vec3& d, double width, double height) {
  const double azimuth = fastAtan2(-d.x(), -d.z());
  const double elevation = fastAtan2(d.y(), std::sqrt(d.x() * d.x() + d.z() * d.z()));
  double u = (0.5 - azimuth / (2 * kPi)) * width - 0.5;
  if (u >= width - 0.5) u -= width;
  return Vec2(u, (0.5 - elevation / kPi) * height - 0.5);
}

}  // namespace

Panorama Panorama::fromImage(const cv::Mat& image, const std::string& name) {
  if (image.empty()) throw PanoramaError(name + ": empty image");
  if (image.cols != 2 * image.rows)
    throw PanoramaError(name + ": a panorama must be 2:1 (width = 2 x height), got " +
                        sizeText(image));
  Panorama p;
  p.name_ = name;
  Decoded decoded = decode(image, name);
  p.levels_ = {decoded.grey};
  p.colour_ = decoded.colour;
  p.pyramid_ = std::make_shared<Pyramid>(p.levels_.front(), p.colour_, levelCountFor(image.rows));
  return p;
}

ImageHeader readPanoramaHeader(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::none)
    throw PanoramaError(path + ": cannot access: " + ec.message());
  if (!std::filesystem::exists(status)) throw PanoramaError(path + ": no such file");
  if (std::filesystem::is_directory(status))
    throw PanoramaError(path + ": is a directory, not an image");
  // The header first: a file claiming a huge image is refused before the decoder
  // allocates for it, and a FIFO or device is refused without blocking on it.
  std::string why;
  std::optional<ImageHeader> header;
  try {
    header = readImageFileHeader(path, kMaxPanoramaFileBytes, &why);
  } catch (const FileReadError& e) {
    throw PanoramaError(e.what());
  }
  if (!header) throw PanoramaError(path + ": cannot read image: " + why);
  if (header->width != 2 * header->height)
    throw PanoramaError(path + ": a panorama must be 2:1 (width = 2 x height), got " +
                        describeImage(*header));
  if (header->width > kMaxPanoramaWidthPx)
    throw PanoramaError(path + ": the image is " + describeImage(*header) +
                        ", more than the largest panorama read (" +
                        std::to_string(kMaxPanoramaWidthPx) + "x" +
                        std::to_string(kMaxPanoramaWidthPx / 2) + ")");
  return *header;
}

Panorama Panorama::load(const std::string& path) {
  readPanoramaHeader(path);
  enableOpenExr();
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw PanoramaError(path + ": cannot decode image: " + e.what());
  }
  if (image.empty()) {
    std::string hint;
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".exr" || ext == ".EXR") {
      const char* env = std::getenv("OPENCV_IO_ENABLE_OPENEXR");
      if (env && std::string(env) != "1" && std::string(env) != "ON")
        hint = " (OPENCV_IO_ENABLE_OPENEXR is set to '" + std::string(env) + "')";
    }
    throw PanoramaError(path + ": cannot read image: corrupt, truncated or not JPEG, PNG or " +
                        "OpenEXR" + hint);
  }
  return fromImage(image, path);
}

int Panorama::levelCount() const { return levelCountFor(height()); }

const cv::Mat& Panorama::Pyramid::Stack::level(size_t k) {
  if (k > 0) std::call_once(levelsOnce, [this] { buildLevels(levels); });
  return levels[k];
}

const cv::Mat& Panorama::Pyramid::Stack::paddedLevel(size_t k) {
  const cv::Mat& source = level(k);
  std::call_once(paddedOnce[k], [&] {
    cv::Mat wrapped;
    cv::copyMakeBorder(source, wrapped, 0, 0, 1, 1, cv::BORDER_WRAP);
    cv::copyMakeBorder(wrapped, padded[k], 1, 1, 0, 0, cv::BORDER_REPLICATE);
  });
  return padded[k];
}

const cv::Mat& Panorama::level(int k) const {
  assert(pyramid_ && "level() of a moved-from Panorama");
  assert(k >= 0 && k < levelCount());
  if (k <= 0) return grey();  // the same object as grey()
  return pyramid_->grey.level(static_cast<size_t>(std::min(k, levelCount() - 1)));
}

const cv::Mat& Panorama::paddedLevel(int k) const {
  assert(pyramid_ && "paddedLevel() of a moved-from Panorama");
  assert(k >= 0 && k < levelCount());
  return pyramid_->grey.paddedLevel(static_cast<size_t>(std::clamp(k, 0, levelCount() - 1)));
}

const cv::Mat& Panorama::colourLevel(int k) const {
  assert(pyramid_ && "colourLevel() of a moved-from Panorama");
  assert(hasColour() && k >= 0 && k < levelCount());
  if (k <= 0) return colour_;  // the same object as colour()
  return pyramid_->colour.level(static_cast<size_t>(std::min(k, levelCount() - 1)));
}

const cv::Mat& Panorama::paddedColourLevel(int k) const {
  assert(pyramid_ && "paddedColourLevel() of a moved-from Panorama");
  assert(hasColour() && k >= 0 && k < levelCount());
  return pyramid_->colour.paddedLevel(static_cast<size_t>(std::clamp(k, 0, levelCount() - 1)));
}

Vec2 Panorama::pixelFromDirection(const Vec3& d, int width, int height) {
  const double azimuth = std::atan2(-d.x(), -d.z());
  // asin(y / |d|), computed as atan2 for accuracy near the poles.
  const double elevation = std::atan2(d.y(), std::sqrt(d.x() * d.x() + d.z() * d.z()));
  double u = (0.5 - azimuth / (2 * kPi)) * width - 0.5;
  if (u >= width - 0.5) u -= width;  // azimuth -180 is +180: column -0.5
  return Vec2(u, (0.5 - elevation / kPi) * height - 0.5);
}

Vec3 Panorama::directionFromPixel(const Vec2& pixel, int width, int height) {
  const double azimuth = (0.5 - (pixel.x() + 0.5) / width) * 2 * kPi;
  const double elevation = (0.5 - (pixel.y() + 0.5) / height) * kPi;
  const double c = std::cos(elevation);
  return Vec3(-std::sin(azimuth) * c, std::sin(elevation), -std::cos(azimuth) * c);
}

PanoramaCamera::PanoramaCamera(std::shared_ptr<const Panorama> panorama,
                               const CameraIntrinsics& intrinsics)
    : panorama_(std::move(panorama)), camera_(intrinsics) {
  if (!panorama_) throw std::invalid_argument("PanoramaCamera: no panorama");
  const std::string problem = intrinsics.check();
  if (!problem.empty()) throw std::invalid_argument("PanoramaCamera: " + problem);
  const int w = intrinsics.width, h = intrinsics.height;
  rays_.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      rays_[static_cast<size_t>(y) * w + x] = camera_.backProject(Vec2(x, y));
  gridCols_ = (w + kCellPx - 1) / kCellPx + 1;
  gridRows_ = (h + kCellPx - 1) / kCellPx + 1;
  gridRays_.resize(static_cast<size_t>(gridCols_) * static_cast<size_t>(gridRows_));
  for (int j = 0; j < gridRows_; ++j)
    for (int i = 0; i < gridCols_; ++i)
      gridRays_[static_cast<size_t>(j) * gridCols_ + i] =
          camera_.backProject(Vec2(i * kCellPx, j * kCellPx));

  // Distortion has no first-order effect at the centre, so a centre pixel spans 1/f rad.
  const double footprint = panorama_->width() / (2 * kPi * std::min(intrinsics.fx, intrinsics.fy));
  if (footprint >= 2)
    level_ =
        std::min(static_cast<int>(std::floor(std::log2(footprint))), panorama_->levelCount() - 1);
  panorama_->paddedLevel(level_);  // build it now, not in the first render
}

void PanoramaCamera::computeGrid(const Mat3& R_VW, Grid& grid) const {
  const cv::Mat& src = panorama_->level(level_);
  const double levelW = src.cols;
  const int cols = gridCols_, rows = gridRows_;
  grid.R_WV = R_VW.transpose();
  grid.u.resize(gridRays_.size());
  grid.v.resize(gridRays_.size());
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    for (size_t n = static_cast<size_t>(range.start) * cols;
         n < static_cast<size_t>(range.end) * cols; ++n) {
      const Vec2 p = panoramaPixel(grid.R_WV * gridRays_[n], src.cols, src.rows);
      grid.u[n] = p.x();
      grid.v[n] = p.y();
    }
  });

  grid.step.assign(static_cast<size_t>(cols - 1) * (rows - 1), 1);
  if (cols < 3 || rows < 3) return;  // too few points to judge the curvature: all exact
  auto at = [&](const std::vector<double>& g, int i, int j) {
    return g[static_cast<size_t>(j) * cols + i];
  };
  auto wrap = [&](double d) { return wrapSigned(d, levelW); };
  // Second differences along x and y (u unwrapped) at grid point (i, j), or at the nearest
  // point that has both neighbours: h^2 times the map's second derivatives there.
  auto ddx = [&](const std::vector<double>& g, bool periodic, int i, int j) {
    i = std::clamp(i, 1, cols - 2);
    const double a = at(g, i, j) - at(g, i - 1, j), b = at(g, i + 1, j) - at(g, i, j);
    return periodic ? wrap(b) - wrap(a) : b - a;
  };
  auto ddy = [&](const std::vector<double>& g, bool periodic, int i, int j) {
    j = std::clamp(j, 1, rows - 2);
    const double a = at(g, i, j) - at(g, i, j - 1), b = at(g, i, j + 1) - at(g, i, j);
    return periodic ? wrap(b) - wrap(a) : b - a;
  };
  for (int j = 0; j + 1 < rows; ++j)
    for (int i = 0; i + 1 < cols; ++i) {
      // Around a pole azimuth winds by 360 deg, or jumps by up to 180 deg along an edge
      // (the image of a great-circle arc): only the exact map will do there.
      const double e1 = wrap(at(grid.u, i + 1, j) - at(grid.u, i, j));
      const double e2 = wrap(at(grid.u, i + 1, j + 1) - at(grid.u, i + 1, j));
      const double e3 = wrap(at(grid.u, i, j + 1) - at(grid.u, i + 1, j + 1));
      const double e4 = wrap(at(grid.u, i, j) - at(grid.u, i, j + 1));
      const double maxEdge = std::max({std::abs(e1), std::abs(e2), std::abs(e3), std::abs(e4)});
      if (maxEdge > levelW / 8 || std::abs(e1 + e2 + e3 + e4) > levelW / 2) continue;
      // The bilinear error at (s, t) in the cell is s(1-s)/2 h^2 f_xx + t(1-t)/2 h^2 f_yy to
      // second order (f_xy is interpolated exactly); over the cell, and over the range of
      // the second differences at its corners, its largest size is this bound.
      double error = 0;
      for (int c = 0; c < 2; ++c) {
        const std::vector<double>& g = c == 0 ? grid.u : grid.v;
        const bool periodic = c == 0;
        const auto [xMin, xMax] =
            std::minmax({ddx(g, periodic, i, j), ddx(g, periodic, i + 1, j),
                         ddx(g, periodic, i, j + 1), ddx(g, periodic, i + 1, j + 1)});
        const auto [yMin, yMax] =
            std::minmax({ddy(g, periodic, i, j), ddy(g, periodic, i + 1, j),
                         ddy(g, periodic, i, j + 1), ddy(g, periodic, i + 1, j + 1)});
        error = std::max({error, std::max(0.0, xMax) + std::max(0.0, yMax),
                          -(std::min(0.0, xMin) + std::min(0.0, yMin))});
      }
      error /= 8;
      int step = kCellPx;
      for (; step > 1 && error > kMapTolerancePx; step /= 2) error /= 4;  // h^2 scaling
      grid.step[static_cast<size_t>(j) * (cols - 1) + i] = step;
    }
}

namespace {

// Values of the map at the four corners of a block, u unwrapped to be continuous.
struct Corners {
  double u00, u10, u01, u11;  // first index x, second y
  double v00, v10, v01, v11;
};

// Writes the bilinear interpolation of a block's corners (spaced `step` px) into the
// block's pixels [x0, x0 + cols) x [row0, row0 + rows) of `band` (CV_32FC2), u wrapped to
// [-0.5, W - 0.5) and v clamped to [-0.5, H - 0.5), both then shifted by `offset`.
void interpolateBlock(const Corners& c, int step, int x0, int row0, int cols, int rows,
                      double levelW, double levelH, float offset, cv::Mat& band) {
  const double uMin = std::min({c.u00, c.u10, c.u01, c.u11});
  const double uMax = std::max({c.u00, c.u10, c.u01, c.u11});
  // Interpolated values stay within the corners' range, so only a block that straddles the
  // seam needs wrapping, and none needs clamping (the exact corners are in range; the
  // padding absorbs float rounding).
  const bool inRange = uMin >= -0.5 && uMax < levelW - 0.5;
  const float w = static_cast<float>(levelW);
  const float wrapAt = static_cast<float>(levelW - 0.5), vMax = static_cast<float>(levelH - 0.5);
  for (int r = 0; r < rows; ++r) {
    const double t = static_cast<double>(r) / step;
    const double uL = c.u00 + (c.u01 - c.u00) * t, uR = c.u10 + (c.u11 - c.u10) * t;
    const double vL = c.v00 + (c.v01 - c.v00) * t, vR = c.v10 + (c.v11 - c.v10) * t;
    const float du = static_cast<float>((uR - uL) / step);
    const float dv = static_cast<float>((vR - vL) / step);
    float* out = band.ptr<float>(row0 + r) + 2 * x0;
    int k = 0;
    if (inRange) {
      const float u0 = static_cast<float>(uL) + offset, v0 = static_cast<float>(vL) + offset;
#if CV_SIMD128
      const cv::v_float32x4 ramp(0, 1, 2, 3);
      const cv::v_float32x4 vu0 = cv::v_setall_f32(u0), vdu = cv::v_setall_f32(du);
      const cv::v_float32x4 vv0 = cv::v_setall_f32(v0), vdv = cv::v_setall_f32(dv);
      for (; k + 4 <= cols; k += 4) {
        const cv::v_float32x4 kk = ramp + cv::v_setall_f32(static_cast<float>(k));
        cv::v_store_interleave(out + 2 * k, cv::v_fma(kk, vdu, vu0), cv::v_fma(kk, vdv, vv0));
      }
#endif
      for (; k < cols; ++k) {
        out[2 * k] = u0 + du * static_cast<float>(k);
        out[2 * k + 1] = v0 + dv * static_cast<float>(k);
      }
    } else {
      const float u0 = static_cast<float>(uL), v0 = static_cast<float>(vL);
      for (; k < cols; ++k) {
        float u = u0 + du * static_cast<float>(k);
        if (u >= wrapAt) u -= w;
        if (u < -0.5f) u += w;
        const float v = std::min(std::max(v0 + dv * static_cast<float>(k), -0.5f), vMax);
        out[2 * k] = u + offset;
        out[2 * k + 1] = v + offset;
      }
    }
  }
}

}  // namespace

void PanoramaCamera::mapBand(const Grid& grid, int cellRow, float offset, cv::Mat& band) const {
  const cv::Mat& src = panorama_->level(level_);
  const double levelW = src.cols, levelH = src.rows;
  const int w = camera_.width(), h = camera_.height();
  const int y0 = cellRow * kCellPx;
  const int rows = std::min(kCellPx, h - y0);
  const int cols = gridCols_;
  auto at = [&](const std::vector<double>& g, int i, int j) {
    return g[static_cast<size_t>(j) * cols + i];
  };
  auto wrap = [&](double d) { return wrapSigned(d, levelW); };
  // The exact map at pixel (x, y), which may lie just past the image on the last cells.
  auto exact = [&](int x, int y) {
    const Vec3 ray =
        x < w && y < h ? rays_[static_cast<size_t>(y) * w + x] : camera_.backProject(Vec2(x, y));
    return panoramaPixel(grid.R_WV * ray, src.cols, src.rows);
  };
  auto corners = [&](const Vec2& p00, const Vec2& p10, const Vec2& p01, const Vec2& p11) {
    return Corners{p00.x(),
                   p00.x() + wrap(p10.x() - p00.x()),
                   p00.x() + wrap(p01.x() - p00.x()),
                   p00.x() + wrap(p11.x() - p00.x()),
                   p00.y(),
                   p10.y(),
                   p01.y(),
                   p11.y()};
  };
  std::vector<Vec2> sub;
  for (int i = 0; i + 1 < cols; ++i) {
    const int x0 = i * kCellPx;
    const int cellCols = std::min(kCellPx, w - x0);
    const Vec2 p00(at(grid.u, i, cellRow), at(grid.v, i, cellRow));
    const Vec2 p10(at(grid.u, i + 1, cellRow), at(grid.v, i + 1, cellRow));
    const Vec2 p01(at(grid.u, i, cellRow + 1), at(grid.v, i, cellRow + 1));
    const Vec2 p11(at(grid.u, i + 1, cellRow + 1), at(grid.v, i + 1, cellRow + 1));

    const int step = grid.step[static_cast<size_t>(cellRow) * (cols - 1) + i];
    if (step == kCellPx) {
      interpolateBlock(corners(p00, p10, p01, p11), kCellPx, x0, 0, cellCols, rows, levelW, levelH,
                       offset, band);
    } else if (step > 1) {
      const int n = kCellPx / step + 1;
      sub.resize(static_cast<size_t>(n) * n);
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a)
          if (a % (n - 1) != 0 || b % (n - 1) != 0)  // the corners are known
            sub[static_cast<size_t>(b) * n + a] = exact(x0 + a * step, y0 + b * step);
      sub.front() = p00;
      sub[static_cast<size_t>(n) - 1] = p10;
      sub[static_cast<size_t>(n) * (n - 1)] = p01;
      sub.back() = p11;
      for (int b = 0; b + 1 < n && b * step < rows; ++b)
        for (int a = 0; a + 1 < n && a * step < cellCols; ++a) {
          const size_t k = static_cast<size_t>(b) * n + a;
          interpolateBlock(corners(sub[k], sub[k + 1], sub[k + n], sub[k + n + 1]), step,
                           x0 + a * step, b * step, std::min(step, cellCols - a * step),
                           std::min(step, rows - b * step), levelW, levelH, offset, band);
        }
    } else {
      for (int r = 0; r < rows; ++r) {
        float* out = band.ptr<float>(r) + 2 * x0;
        for (int k = 0; k < cellCols; ++k) {
          const Vec2 p = exact(x0 + k, y0 + r);
          out[2 * k] = static_cast<float>(p.x()) + offset;
          out[2 * k + 1] = static_cast<float>(p.y()) + offset;
        }
      }
    }
  }
}

cv::Mat PanoramaCamera::sampleMap(const Mat3& R_VW) const {
  Grid grid;
  computeGrid(R_VW, grid);
  cv::Mat map(camera_.height(), camera_.width(), CV_32FC2);
  for (int j = 0; j + 1 < gridRows_; ++j) {
    cv::Mat band = map.rowRange(j * kCellPx, std::min((j + 1) * kCellPx, camera_.height()));
    mapBand(grid, j, 0.0f, band);
  }
  return map;
}

void PanoramaCamera::render(const Mat3& R_VW, cv::Mat& out) const {
  renderInto(R_VW, out, nullptr);
}

void PanoramaCamera::renderWithColour(const Mat3& R_VW, cv::Mat& grey, cv::Mat& colour) const {
  if (!panorama_->hasColour()) colour.release();
  renderInto(R_VW, grey, panorama_->hasColour() ? &colour : nullptr);
}

void PanoramaCamera::renderInto(const Mat3& R_VW, cv::Mat& out, cv::Mat* colour) const {
  const int w = camera_.width(), h = camera_.height();
  out.create(h, w, CV_8UC1);
  if (colour) colour->create(h, w, CV_8UC3);
  Grid grid;
  computeGrid(R_VW, grid);
  // The padded level has its pixel (u, v) at (u + 1, v + 1) and covers every coordinate
  // the map holds, taps included, so remap never meets a border (which could not wrap
  // in u while clamping in v).
  const cv::Mat& src = panorama_->paddedLevel(level_);
  const cv::Mat* colourSrc = colour ? &panorama_->paddedColourLevel(level_) : nullptr;
  cv::parallel_for_(cv::Range(0, gridRows_ - 1), [&](const cv::Range& range) {
    cv::Mat band;
    for (int j = range.start; j < range.end; ++j) {
      const int y0 = j * kCellPx, y1 = std::min(y0 + kCellPx, h);
      band.create(y1 - y0, w, CV_32FC2);
      mapBand(grid, j, 1.0f, band);
      cv::Mat dst = out.rowRange(y0, y1);
      cv::remap(src, dst, band, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      if (colourSrc) {
        cv::Mat colourDst = colour->rowRange(y0, y1);
        cv::remap(*colourSrc, colourDst, band, cv::noArray(), cv::INTER_LINEAR,
                  cv::BORDER_REPLICATE);
      }
    }
  });
}

cv::Mat PanoramaCamera::render(const Mat3& R_VW) const {
  cv::Mat out;
  render(R_VW, out);
  return out;
}

}  // namespace vantage
