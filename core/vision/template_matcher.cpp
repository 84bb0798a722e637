#include "core/vision/template_matcher.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#define VANTAGE_HAVE_X86 1
#else
#define VANTAGE_HAVE_X86 0
#endif

// Every kernel below has a portable scalar version and, on x86, an AVX2 one compiled with
// __attribute__((target("avx2"))) and chosen at run time (so the binary still runs on any
// x86-64). Both compute the same integers; the tests compare them with each other and with
// straightforward references.

namespace vantage {
namespace {

std::atomic<bool> gSimdEnabled{true};

bool cpuHasAvx2() {
#if VANTAGE_HAVE_X86
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

bool useAvx2() { return gSimdEnabled.load(std::memory_order_relaxed) && cpuHasAvx2(); }

// ---------------------------------------------------------------------------------------
// Rotated bilinear sampling.
//
// The patch's bounding box (plus a pixel on each side, replicated where the image ends) is
// first copied into a buffer that interleaves each image row with the next: byte pair
// (row r, column x) = (I(r, x), I(r + 1, x)). The four taps of a sample at (x, y) are then
// the 4 consecutive bytes at pair (y, x): one 32-bit load (an AVX2 gather for 8 samples),
// never outside the buffer, and the image's edge needs no special case.
//
// Sample coordinates are fixed point with 16 fraction bits, relative to the buffer, and
// advance by a constant step along each output row (the mapping is affine); each row starts
// from exact coordinates. Bilinear weights use the top 8 fraction bits (1/256 px; OpenCV's
// warpAffine uses 1/32). The 16 bits keep the step's rounding error below 0.001 px over a
// row; the 1/512 px added to every coordinate rounds the weights instead of truncating.

constexpr int kPosBits = 16;
constexpr int kPosOne = 1 << kPosBits;
constexpr int kPosRound = 1 << (kPosBits - 9);

// The interleaved copy of image rows y0 .. y0 + rows (pairs) and columns x0 .. x0 + cols - 1,
// with coordinates outside the image clamped to its edge.
struct PairBuffer {
  std::vector<uint8_t> data;
  std::vector<int32_t> rowX, rowY;  // the patch rows' first samples (see PatchWalk)
  int x0 = 0, y0 = 0, cols = 0, rows = 0;
  size_t step() const { return 2 * static_cast<size_t>(cols); }
};

// dst = (a[0], b[0], a[1], b[1], ...) for count pairs.
void interleaveRowScalar(const uint8_t* a, const uint8_t* b, int count, uint8_t* dst) {
  for (int k = 0; k < count; ++k) {
    dst[2 * k] = a[k];
    dst[2 * k + 1] = b[k];
  }
}

#if VANTAGE_HAVE_X86
__attribute__((target("avx2"))) void interleaveRowAvx2(const uint8_t* a, const uint8_t* b,
                                                       int count, uint8_t* dst) {
  int k = 0;
  for (; k + 16 <= count; k += 16) {
    const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k));
    const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + k));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 2 * k), _mm_unpacklo_epi8(va, vb));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 2 * k + 16), _mm_unpackhi_epi8(va, vb));
  }
  interleaveRowScalar(a + k, b + k, count - k, dst + 2 * k);
}
#endif

void fillPairBuffer(const cv::Mat& image, bool avx2, PairBuffer& buf) {
  buf.data.resize(buf.step() * buf.rows);
  // Buffer columns [inFrom, inTo) map inside the image; the others repeat its edge columns.
  const int inFrom = std::clamp(-buf.x0, 0, buf.cols);
  const int inTo = std::clamp(image.cols - buf.x0, inFrom, buf.cols);
  const int last = image.cols - 1;
  for (int r = 0; r < buf.rows; ++r) {
    const uint8_t* a = image.ptr<uint8_t>(std::clamp(buf.y0 + r, 0, image.rows - 1));
    const uint8_t* b = image.ptr<uint8_t>(std::clamp(buf.y0 + r + 1, 0, image.rows - 1));
    uint8_t* dst = buf.data.data() + r * buf.step();
    for (int k = 0; k < inFrom; ++k) dst[2 * k] = a[0], dst[2 * k + 1] = b[0];
    const int first = buf.x0 + inFrom;  // its image column
#if VANTAGE_HAVE_X86
    if (avx2) {
      interleaveRowAvx2(a + first, b + first, inTo - inFrom, dst + 2 * inFrom);
    } else
#endif
    {
      interleaveRowScalar(a + first, b + first, inTo - inFrom, dst + 2 * inFrom);
    }
    for (int k = inTo; k < buf.cols; ++k) dst[2 * k] = a[last], dst[2 * k + 1] = b[last];
  }
  (void)avx2;
}

// Where a patch samples the buffer: each row's first sample and the per-sample step along a
// row, fixed point, relative to the buffer.
struct PatchWalk {
  const int32_t* rowX;
  const int32_t* rowY;
  int32_t dx, dy;
};

// The taps p = (I(y, x), I(y + 1, x), I(y, x + 1), I(y + 1, x + 1)) with 8-bit weights:
// exactly what the AVX2 kernel computes.
inline uint8_t bilinear(const uint8_t* p, int fx, int fy) {
  const int left = p[0] * 256 + (p[1] - p[0]) * fy;
  const int right = p[2] * 256 + (p[3] - p[2]) * fy;
  return static_cast<uint8_t>((left * 256 + (right - left) * fx + (1 << 15)) >> 16);
}

void samplePatchScalar(const uint8_t* buf, size_t step, const PatchWalk& w, cv::Mat& out) {
  for (int j = 0; j < out.rows; ++j) {
    uint8_t* dst = out.ptr<uint8_t>(j);
    int32_t x = w.rowX[j], y = w.rowY[j];
    for (int i = 0; i < out.cols; ++i, x += w.dx, y += w.dy) {
      const uint8_t* p =
          buf + static_cast<size_t>(y >> kPosBits) * step + 2 * static_cast<size_t>(x >> kPosBits);
      dst[i] = bilinear(p, (x >> 8) & 255, (y >> 8) & 255);
    }
  }
}

#if VANTAGE_HAVE_X86
// Eight samples per step: one gather fetches their taps, a byte shuffle splits them into the
// 16-bit pairs (top, bottom) of the left and right columns, one madd each applies the
// vertical weights, 32-bit arithmetic the horizontal ones. One loop over the whole patch
// keeps several gathers in flight.
__attribute__((target("avx2"))) void samplePatchAvx2(const uint8_t* buf, size_t step,
                                                     const PatchWalk& w, cv::Mat& out) {
  const int width = out.cols;
  if (width < 8) return samplePatchScalar(buf, step, w, out);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i laneX = _mm256_mullo_epi32(lane, _mm256_set1_epi32(w.dx));
  const __m256i laneY = _mm256_mullo_epi32(lane, _mm256_set1_epi32(w.dy));
  const __m256i rowStep = _mm256_set1_epi32(static_cast<int>(step));
  const __m256i byteMask = _mm256_set1_epi32(0xFF);
  const __m256i w256 = _mm256_set1_epi32(256);
  const __m256i half = _mm256_set1_epi32(1 << 15);
  // Per 32-bit lane: its bytes (0, 1) and (2, 3), zero-extended to 16 bits (-1 gives zero).
  const __m256i leftTaps =
      _mm256_setr_epi8(0, -1, 1, -1, 4, -1, 5, -1, 8, -1, 9, -1, 12, -1, 13, -1, 0, -1, 1, -1, 4,
                       -1, 5, -1, 8, -1, 9, -1, 12, -1, 13, -1);
  const __m256i rightTaps = _mm256_add_epi8(leftTaps, _mm256_set1_epi16(2));
  const int* base = reinterpret_cast<const int*>(buf);
  for (int j = 0; j < out.rows; ++j) {
    uint8_t* dst = out.ptr<uint8_t>(j);
    // Samples i .. i + 7; the last block ends at the row's end, overlapping the one before
    // when the width is not a multiple of 8 (the overlap is written twice, the same).
    for (int i = 0;; i += 8) {
      i = std::min(i, width - 8);
      const __m256i x = _mm256_add_epi32(_mm256_set1_epi32(w.rowX[j] + i * w.dx), laneX);
      const __m256i y = _mm256_add_epi32(_mm256_set1_epi32(w.rowY[j] + i * w.dy), laneY);
      const __m256i offset =
          _mm256_add_epi32(_mm256_mullo_epi32(_mm256_srli_epi32(y, kPosBits), rowStep),
                           _mm256_slli_epi32(_mm256_srli_epi32(x, kPosBits), 1));
      const __m256i taps = _mm256_i32gather_epi32(base, offset, 1);
      const __m256i fx = _mm256_and_si256(_mm256_srli_epi32(x, 8), byteMask);
      const __m256i fy = _mm256_and_si256(_mm256_srli_epi32(y, 8), byteMask);
      const __m256i weights =
          _mm256_or_si256(_mm256_sub_epi32(w256, fy), _mm256_slli_epi32(fy, 16));
      const __m256i left = _mm256_madd_epi16(_mm256_shuffle_epi8(taps, leftTaps), weights);
      const __m256i right = _mm256_madd_epi16(_mm256_shuffle_epi8(taps, rightTaps), weights);
      const __m256i v = _mm256_add_epi32(_mm256_slli_epi32(left, 8),
                                         _mm256_mullo_epi32(_mm256_sub_epi32(right, left), fx));
      const __m256i r = _mm256_srli_epi32(_mm256_add_epi32(v, half), 16);
      // 8 x int32 -> 8 bytes: packs work within 128-bit lanes, so join the lanes' first
      // dwords.
      const __m256i bytes = _mm256_packus_epi16(_mm256_packus_epi32(r, r), _mm256_setzero_si256());
      const __m128i joined =
          _mm_unpacklo_epi32(_mm256_castsi256_si128(bytes), _mm256_extracti128_si256(bytes, 1));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + i), joined);
      if (i == width - 8) break;
    }
  }
}
#endif

// ---------------------------------------------------------------------------------------
// Cross-correlation sums.
//
// SSD = sum t^2 - 2 sum t i + sum i^2 and ZNCC need, per placement, the cross term sum t i
// and the window sums sum i, sum i^2; all are exact integers.
//
// Cross terms: the placements are taken in vertical strips of sx columns. A strip's target
// columns are converted to int16 with row stride S = sx + tw - 1, and the template is laid
// out with the same stride, zero past its tw columns. The window of placement (x, y) of the
// strip is then the contiguous run starting at y * S + x, and its cross term one long dot
// product (int16 madd) with the strided template: the zeros cancel whatever lies between
// the window's rows. Strips trade (sx - 1) / tw of wasted multiplications against one
// conversion per strip (for the runtime's 11 placement columns of a 50 px template, strips
// of 4 measured 5% faster than one of 11). Several placements share each template load.
//
// Window sums: column sums of i and i^2 slid down the rows, running sums along them.

constexpr int kVec = 16;  // int16 elements per AVX2 register

// The template with row stride `stride`, zero between and after its rows (to a multiple of
// kVec), and its sums.
struct PreparedTemplate {
  int width = 0, height = 0, stride = 0;
  int length = 0;        // (height - 1) * stride + width: the span a window covers
  int paddedLength = 0;  // length rounded up to kVec
  std::vector<int16_t> flat;
  int64_t sum = 0, sumSq = 0;
  // area * sum (t - mean)^2, exact.
  int64_t scaledVariance() const {
    return static_cast<int64_t>(width) * height * sumSq - sum * sum;
  }
};

// Copies rows y0 .. y0 + rows - 1, columns x .. x + width - 1 of an 8-bit image to int16 dst
// with row stride `stride` (>= width; the elements between rows are left as they are).
void copyColumnsScalar(const cv::Mat& image, int x, int y0, int rows, int width, int stride,
                       int16_t* dst) {
  for (int r = 0; r < rows; ++r) {
    const uint8_t* src = image.ptr<uint8_t>(y0 + r) + x;
    std::copy(src, src + width, dst + static_cast<ptrdiff_t>(r) * stride);
  }
}

// out[k] = sum over length of t[j] * c[k * stride + j], k < count.
void dotRowsScalar(const int16_t* t, const int16_t* c, int stride, int length, int count,
                   int64_t* out) {
  for (int k = 0; k < count; ++k) {
    const int16_t* ck = c + static_cast<ptrdiff_t>(k) * stride;
    int64_t sum = 0;
    for (int j = 0; j < length; ++j) sum += t[j] * ck[j];
    out[k] = sum;
  }
}

// cs[c] += row[c], cs2[c] += row[c]^2 (sign +1) or -= (sign -1), for c < columns.
void accumulateRowScalar(const uint8_t* row, int columns, int sign, int32_t* cs, int32_t* cs2) {
  for (int c = 0; c < columns; ++c) {
    cs[c] += sign * row[c];
    cs2[c] += sign * row[c] * row[c];
  }
}

#if VANTAGE_HAVE_X86
__attribute__((target("avx2"))) void copyColumnsAvx2(const cv::Mat& image, int x, int y0, int rows,
                                                     int width, int stride, int16_t* dst) {
  if (width < kVec) {
    copyColumnsScalar(image, x, y0, rows, width, stride, dst);
    return;
  }
  for (int r = 0; r < rows; ++r) {
    const uint8_t* src = image.ptr<uint8_t>(y0 + r) + x;
    int16_t* d = dst + static_cast<ptrdiff_t>(r) * stride;
    // Whole 16-byte chunks, then one ending at the row's end (overlapping the one before).
    for (int j = 0;; j += kVec) {
      j = std::min(j, width - kVec);
      const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + j));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + j), _mm256_cvtepu8_epi16(bytes));
      if (j == width - kVec) break;
    }
  }
}

__attribute__((target("avx2"))) inline int64_t horizontalSum(__m256i v) {
  // Widen to int64 before adding: each lane is safe in int32, their total might not be.
  const __m256i s = _mm256_add_epi64(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(v)),
                                     _mm256_cvtepi32_epi64(_mm256_extracti128_si256(v, 1)));
  const __m128i s2 = _mm_add_epi64(_mm256_castsi256_si128(s), _mm256_extracti128_si256(s, 1));
  return _mm_cvtsi128_si64(s2) + _mm_extract_epi64(s2, 1);
}

// K placements at once: K accumulators stay in registers and each template vector is loaded
// once. length is a multiple of kVec.
template <int K>
__attribute__((target("avx2"))) void dotRowsAvx2K(const int16_t* t, const int16_t* c, int stride,
                                                  int length, int64_t* out) {
  __m256i acc[K];
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) acc[k] = _mm256_setzero_si256();
  for (int j = 0; j < length; j += kVec) {
    const __m256i tv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(t + j));
#pragma GCC unroll 8
    for (int k = 0; k < K; ++k) {
      const __m256i cv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + k * stride + j));
      acc[k] = _mm256_add_epi32(acc[k], _mm256_madd_epi16(tv, cv));
    }
  }
#pragma GCC unroll 8
  for (int k = 0; k < K; ++k) out[k] = horizontalSum(acc[k]);
}

__attribute__((target("avx2"))) void dotRowsAvx2(const int16_t* t, const int16_t* c, int stride,
                                                 int length, int count, int64_t* out) {
  constexpr int kBlock = 8;  // 8 accumulators + template + operand: 10 of 16 registers
  for (; count >= kBlock; count -= kBlock, c += kBlock * stride, out += kBlock) {
    dotRowsAvx2K<kBlock>(t, c, stride, length, out);
  }
  switch (count) {
    case 7:
      dotRowsAvx2K<7>(t, c, stride, length, out);
      break;
    case 6:
      dotRowsAvx2K<6>(t, c, stride, length, out);
      break;
    case 5:
      dotRowsAvx2K<5>(t, c, stride, length, out);
      break;
    case 4:
      dotRowsAvx2K<4>(t, c, stride, length, out);
      break;
    case 3:
      dotRowsAvx2K<3>(t, c, stride, length, out);
      break;
    case 2:
      dotRowsAvx2K<2>(t, c, stride, length, out);
      break;
    case 1:
      dotRowsAvx2K<1>(t, c, stride, length, out);
      break;
    default:
      break;
  }
}

__attribute__((target("avx2"))) void accumulateRowAvx2(const uint8_t* row, int columns, int sign,
                                                       int32_t* cs, int32_t* cs2) {
  int c = 0;
  for (; c + 8 <= columns; c += 8) {
    __m256i v = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + c)));
    const __m256i sq = _mm256_madd_epi16(v, v);  // each int32 lane holds one value < 2^8
    __m256i* s = reinterpret_cast<__m256i*>(cs + c);
    __m256i* s2 = reinterpret_cast<__m256i*>(cs2 + c);
    if (sign > 0) {
      _mm256_storeu_si256(s, _mm256_add_epi32(_mm256_loadu_si256(s), v));
      _mm256_storeu_si256(s2, _mm256_add_epi32(_mm256_loadu_si256(s2), sq));
    } else {
      _mm256_storeu_si256(s, _mm256_sub_epi32(_mm256_loadu_si256(s), v));
      _mm256_storeu_si256(s2, _mm256_sub_epi32(_mm256_loadu_si256(s2), sq));
    }
  }
  accumulateRowScalar(row + c, columns - c, sign, cs + c, cs2 + c);
}

__attribute__((target("avx2"))) void templateSumsAvx2(const int16_t* flat, int paddedLength,
                                                      int64_t& sum, int64_t& sumSq) {
  const __m256i ones = _mm256_set1_epi16(1);
  __m256i s = _mm256_setzero_si256(), s2 = _mm256_setzero_si256();
  for (int j = 0; j < paddedLength; j += kVec) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(flat + j));
    s = _mm256_add_epi32(s, _mm256_madd_epi16(v, ones));
    s2 = _mm256_add_epi32(s2, _mm256_madd_epi16(v, v));
  }
  sum = horizontalSum(s);
  sumSq = horizontalSum(s2);
}
#endif

// The most template pixels for which the AVX2 kernels' int32 lanes cannot overflow: each of
// the 8 lanes sums area / 8 products of at most 255^2.
constexpr int64_t kMaxAvx2Area = 8 * (std::numeric_limits<int32_t>::max() / (255 * 255));

bool avx2For(const cv::Mat& tmpl) {
  return useAvx2() && static_cast<int64_t>(tmpl.cols) * tmpl.rows <= kMaxAvx2Area;
}

void prepareTemplate(const cv::Mat& tmpl, int stride, bool avx2, PreparedTemplate& out) {
  // Only the rows are written below: the zeros between and after them stay from the last
  // call with the same layout.
  if (out.width != tmpl.cols || out.height != tmpl.rows || out.stride != stride) {
    out.width = tmpl.cols;
    out.height = tmpl.rows;
    out.stride = stride;
    out.length = (tmpl.rows - 1) * stride + tmpl.cols;
    out.paddedLength = (out.length + kVec - 1) / kVec * kVec;
    out.flat.resize(out.paddedLength);
    std::fill(out.flat.begin(), out.flat.end(), 0);
  }
#if VANTAGE_HAVE_X86
  if (avx2) {
    copyColumnsAvx2(tmpl, 0, 0, tmpl.rows, tmpl.cols, stride, out.flat.data());
    templateSumsAvx2(out.flat.data(), out.paddedLength, out.sum, out.sumSq);
    return;
  }
#endif
  copyColumnsScalar(tmpl, 0, 0, tmpl.rows, tmpl.cols, stride, out.flat.data());
  out.sum = out.sumSq = 0;
  for (int j = 0; j < out.length; ++j) {
    out.sum += out.flat[j];
    out.sumSq += out.flat[j] * out.flat[j];
  }
  (void)avx2;
}

// Placements (top-left corners of the template in the target) of one search: columns
// x0 .. x0 + nx - 1, rows y0 .. y0 + ny - 1.
struct PlacementRect {
  int x0 = 0, y0 = 0, nx = 0, ny = 0;
};

// Reused buffers: after the first calls of a thread no search allocates.
struct Scratch {
  PreparedTemplate tmpl;
  std::vector<int16_t> strip;
  std::vector<int64_t> columnCross;
  std::vector<int32_t> colSum, colSumSq;
  // Integer sums per placement, row-major over the rect.
  std::vector<int64_t> cross, window, windowSq;
  std::vector<double> similarity;
  PairBuffer pairs;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// Window sums sum i and sum i^2 of every placement.
void windowSums(const cv::Mat& target, int tw, int th, const PlacementRect& p, bool avx2,
                Scratch& s) {
  const int columns = p.nx + tw - 1;
  s.colSum.assign(columns, 0);
  s.colSumSq.assign(columns, 0);
  int32_t* cs = s.colSum.data();
  int32_t* cs2 = s.colSumSq.data();
  auto accumulate = [&](int row, int sign) {
    const uint8_t* src = target.ptr<uint8_t>(row) + p.x0;
#if VANTAGE_HAVE_X86
    if (avx2) return accumulateRowAvx2(src, columns, sign, cs, cs2);
#endif
    accumulateRowScalar(src, columns, sign, cs, cs2);
  };
  for (int r = 0; r < th; ++r) accumulate(p.y0 + r, +1);
  for (int y = 0; y < p.ny; ++y) {
    if (y > 0) {
      accumulate(p.y0 + y - 1 + th, +1);
      accumulate(p.y0 + y - 1, -1);
    }
    int64_t sum = 0, sumSq = 0;
    for (int c = 0; c < tw; ++c) sum += cs[c], sumSq += cs2[c];
    int64_t* outSum = s.window.data() + static_cast<ptrdiff_t>(y) * p.nx;
    int64_t* outSumSq = s.windowSq.data() + static_cast<ptrdiff_t>(y) * p.nx;
    for (int x = 0; x < p.nx; ++x) {
      if (x > 0) {
        sum += cs[x - 1 + tw] - cs[x - 1];
        sumSq += cs2[x - 1 + tw] - cs2[x - 1];
      }
      outSum[x] = sum;
      outSumSq[x] = sumSq;
    }
  }
  (void)avx2;
}

// Prepares tmpl and computes the cross and window sums of every placement of the rect.
void correlationSums(const cv::Mat& target, const cv::Mat& tmpl, const PlacementRect& p,
                     Scratch& s) {
  // The column sums hold at most th * 255^2 per int32 lane, far below the area bound.
  const bool avx2 = avx2For(tmpl);
  const int tw = tmpl.cols, th = tmpl.rows;
  const int stripWidth = std::min(p.nx, std::max(4, tw / 12));  // about 6% wasted
  const int stride = stripWidth + tw - 1;
  prepareTemplate(tmpl, stride, avx2, s.tmpl);
  const PreparedTemplate& t = s.tmpl;

  const size_t n = static_cast<size_t>(p.nx) * p.ny;
  s.cross.resize(n);
  s.window.resize(n);
  s.windowSq.resize(n);
  windowSums(target, tw, th, p, avx2, s);

  const int rows = p.ny + th - 1;
  // The last window's dot product reads up to kVec - 2 elements past rows * stride: keep
  // them inside the (initialised) buffer.
  const size_t stripSize = static_cast<size_t>(rows) * stride + kVec;
  if (s.strip.size() < stripSize) s.strip.resize(stripSize);
  s.columnCross.resize(p.ny);
  int64_t* column = s.columnCross.data();
  for (int xs = 0; xs < p.nx; xs += stripWidth) {
    const int count = std::min(stripWidth, p.nx - xs);
#if VANTAGE_HAVE_X86
    if (avx2) {
      copyColumnsAvx2(target, p.x0 + xs, p.y0, rows, count + tw - 1, stride, s.strip.data());
    } else
#endif
    {
      copyColumnsScalar(target, p.x0 + xs, p.y0, rows, count + tw - 1, stride, s.strip.data());
    }
    for (int x = 0; x < count; ++x) {
#if VANTAGE_HAVE_X86
      if (avx2) {
        dotRowsAvx2(t.flat.data(), s.strip.data() + x, stride, t.paddedLength, p.ny, column);
      } else
#endif
      {
        dotRowsScalar(t.flat.data(), s.strip.data() + x, stride, t.length, p.ny, column);
      }
      for (int y = 0; y < p.ny; ++y) s.cross[static_cast<size_t>(y) * p.nx + xs + x] = column[y];
    }
  }
}

// Similarity (see MatchOptions) of every placement of the rect, row-major; leaves the
// prepared template in s.tmpl.
void similarityMap(const cv::Mat& target, const cv::Mat& tmpl, const PlacementRect& p,
                   MatchScore score, Scratch& s) {
  correlationSums(target, tmpl, p, s);
  const PreparedTemplate& t = s.tmpl;
  const int64_t area = static_cast<int64_t>(t.width) * t.height;
  const double scaledVarT = static_cast<double>(t.scaledVariance());
  const size_t n = static_cast<size_t>(p.nx) * p.ny;
  s.similarity.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const int64_t cross = s.cross[k], sum = s.window[k], sumSq = s.windowSq[k];
    double v = 0.0;  // a flat template (or, for ZNCC, a flat window) matches nothing
    if (scaledVarT > 0) {
      if (score == MatchScore::kSsd) {
        const int64_t ssd = t.sumSq - 2 * cross + sumSq;
        v = 1.0 - static_cast<double>(area) * static_cast<double>(ssd) / scaledVarT;
      } else {
        const int64_t scaledVarI = area * sumSq - sum * sum;
        if (scaledVarI > 0) {
          v = static_cast<double>(area * cross - t.sum * sum) /
              std::sqrt(scaledVarT * static_cast<double>(scaledVarI));
        }
      }
    }
    s.similarity[k] = v;
  }
}

// Vertex of the parabola through (-1, a), (0, b), (1, c), for a peak at b; clamped to +-0.5.
double parabolaPeak(double a, double b, double c) {
  const double curvature = a - 2 * b + c;
  if (!(curvature < 0)) return 0.0;
  return std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

// The peak of a similarity map over rect p, which lies inside a search window of fullNx x
// fullNy placements.
struct Peak {
  int x = 0, y = 0;  // placement, in the full window
  double similarity = -std::numeric_limits<double>::infinity();
  double subX = 0, subY = 0;
  double secondBest = -std::numeric_limits<double>::infinity();  // outside the peak's 3x3
};

Peak findPeak(const std::vector<double>& map, const PlacementRect& p, int fullNx, int fullNy) {
  Peak peak;
  int bx = 0, by = 0;
  for (int y = 0; y < p.ny; ++y) {
    for (int x = 0; x < p.nx; ++x) {
      const double v = map[static_cast<size_t>(y) * p.nx + x];
      if (v > peak.similarity) peak.similarity = v, bx = x, by = y;
    }
  }
  for (int y = 0; y < p.ny; ++y) {
    for (int x = 0; x < p.nx; ++x) {
      if (std::abs(x - bx) <= 1 && std::abs(y - by) <= 1) continue;
      peak.secondBest = std::max(peak.secondBest, map[static_cast<size_t>(y) * p.nx + x]);
    }
  }
  peak.x = p.x0 + bx;
  peak.y = p.y0 + by;
  auto at = [&](int x, int y) { return map[static_cast<size_t>(y) * p.nx + x]; };
  // No fit on the window's border (the peak may lie beyond it), nor where the rect has no
  // neighbour.
  if (peak.x > 0 && peak.x < fullNx - 1 && bx > 0 && bx < p.nx - 1) {
    peak.subX = parabolaPeak(at(bx - 1, by), peak.similarity, at(bx + 1, by));
  }
  if (peak.y > 0 && peak.y < fullNy - 1 && by > 0 && by < p.ny - 1) {
    peak.subY = parabolaPeak(at(bx, by - 1), peak.similarity, at(bx, by + 1));
  }
  return peak;
}

MatchResult resultOf(const Peak& peak, double distinctiveness, int fullNx, int fullNy,
                     const MatchOptions& options) {
  MatchResult r;
  r.similarity = peak.similarity;
  // The window's centre placement is ((fullNx - 1) / 2, (fullNy - 1) / 2): where the template
  // centre meets the target centre.
  r.offsetPx =
      Vec2(peak.x - 0.5 * (fullNx - 1) + peak.subX, peak.y - 0.5 * (fullNy - 1) + peak.subY);
  r.distinctiveness = distinctiveness;
  r.onBorder = peak.x == 0 || peak.y == 0 || peak.x == fullNx - 1 || peak.y == fullNy - 1;
  r.reliable = r.similarity >= options.minSimilarity && !r.onBorder;
  return r;
}

double distinctivenessOf(const Peak& peak) {
  return std::isfinite(peak.secondBest) ? peak.similarity - peak.secondBest : 0.0;
}

// Uniqueness from the similarity map of a template against the target around its capture
// point, whose centre placement is the true peak (see kMainLobeLevelSsd in the header).
double uniquenessOf(const std::vector<double>& map, const PlacementRect& p, MatchScore score) {
  const double level = score == MatchScore::kSsd ? kMainLobeLevelSsd : kMainLobeLevelZncc;
  auto at = [&](int x, int y) { return map[static_cast<size_t>(y) * p.nx + x]; };
  // For an odd size difference the true peak lies between two placements: start at either.
  const int cx = (p.nx - 1) / 2, cy = (p.ny - 1) / 2;
  // The first placement from the peak, walking along (dx, dy), where the similarity is
  // below the level; -1 if the walk leaves the map first.
  auto lobeEnd = [&](int dx, int dy) {
    for (int x = cx + dx, y = cy + dy; x >= 0 && y >= 0 && x < p.nx && y < p.ny; x += dx, y += dy) {
      if (at(x, y) < level) return dx != 0 ? x : y;
    }
    return -1;
  };
  const int left = lobeEnd(-1, 0), right = lobeEnd(1, 0), up = lobeEnd(0, -1), down = lobeEnd(0, 1);
  // The template slides along an axis without losing its match (an edge along it, or blur
  // wider than the window): it cannot be told from its own shifted copies.
  if (left < 0 || right < 0 || up < 0 || down < 0) return 0.0;
  double best = -std::numeric_limits<double>::infinity();
  for (int y = 0; y < p.ny; ++y) {
    for (int x = 0; x < p.nx; ++x) {
      if (x > left && x < right && y > up && y < down) continue;  // the main lobe
      best = std::max(best, at(x, y));
    }
  }
  return std::clamp(1.0 - best, 0.0, 1.0);
}

void checkInputs(const cv::Mat& target, const cv::Mat& tmpl) {
  assert(target.type() == CV_8UC1 && tmpl.type() == CV_8UC1);
  assert(!tmpl.empty() && tmpl.cols <= target.cols && tmpl.rows <= target.rows);
  (void)target;
  (void)tmpl;
}

}  // namespace

bool sampleRotatedPatch(const cv::Mat& image, const Vec2& centrePx, double rollDeg, cv::Size size,
                        cv::Mat& out) {
  const double c = std::cos(degToRad(rollDeg)), s = std::sin(degToRad(rollDeg));
  Eigen::Matrix2d axes;
  axes << c, -s, s, c;
  return sampleAffinePatch(image, centrePx, axes, size, out);
}

bool sampleAffinePatch(const cv::Mat& image, const Vec2& centrePx, const Eigen::Matrix2d& axes,
                       cv::Size size, cv::Mat& out) {
  assert(image.type() == CV_8UC1 && size.width > 0 && size.height > 0);
  if (!centrePx.allFinite() || !axes.allFinite()) return false;
  const double halfW = 0.5 * (size.width - 1), halfH = 0.5 * (size.height - 1);
  // The mapping is affine, so the corners bound every sample.
  double xMin = std::numeric_limits<double>::infinity(), xMax = -xMin, yMin = xMin, yMax = -xMin;
  for (double du : {-halfW, halfW}) {
    for (double dv : {-halfH, halfH}) {
      const Vec2 p = centrePx + axes * Vec2(du, dv);
      xMin = std::min(xMin, p.x()), xMax = std::max(xMax, p.x());
      yMin = std::min(yMin, p.y()), yMax = std::max(yMax, p.y());
    }
  }
  // Inside means within the pixel centres' extent, where bilinear needs no extrapolation.
  if (!(xMin >= 0 && yMin >= 0 && xMax <= image.cols - 1 && yMax <= image.rows - 1)) {
    return false;
  }
  // Fixed-point coordinates relative to the patch's box need the box below 16k px.
  assert(xMax - xMin < (1 << 14) && yMax - yMin < (1 << 14));
  out.create(size, CV_8UC1);

  // Fixed-point rounding may move a sample's integer part by one either way: the buffer
  // spans one more pixel before the box and one after its last 2x2 block.
  const bool avx2 = useAvx2();
  PairBuffer& buf = scratch().pairs;
  buf.x0 = static_cast<int>(std::floor(xMin)) - 1;
  buf.y0 = static_cast<int>(std::floor(yMin)) - 1;
  buf.cols = static_cast<int>(std::floor(xMax)) + 3 - buf.x0;
  buf.rows = static_cast<int>(std::floor(yMax)) + 2 - buf.y0;
  fillPairBuffer(image, avx2, buf);

  // Buffer coordinates are at least 1 (the margin), so truncation rounds. Each row starts
  // from exact coordinates, so the step's rounding never accumulates over rows.
  auto fixed = [](double v) { return static_cast<int32_t>(v * kPosOne + 0.5) + kPosRound; };
  buf.rowX.resize(size.height);
  buf.rowY.resize(size.height);
  for (int j = 0; j < size.height; ++j) {
    const Vec2 first = centrePx + axes * Vec2(-halfW, j - halfH);
    buf.rowX[j] = fixed(first.x() - buf.x0);
    buf.rowY[j] = fixed(first.y() - buf.y0);
  }
  const PatchWalk w{buf.rowX.data(), buf.rowY.data(),
                    static_cast<int32_t>(std::lround(axes(0, 0) * kPosOne)),
                    static_cast<int32_t>(std::lround(axes(1, 0) * kPosOne))};
#if VANTAGE_HAVE_X86
  if (avx2) {
    samplePatchAvx2(buf.data.data(), buf.step(), w, out);
    return true;
  }
#endif
  samplePatchScalar(buf.data.data(), buf.step(), w, out);
  return true;
}

MatchResult matchTemplate(const cv::Mat& target, const cv::Mat& tmpl, const MatchOptions& options) {
  checkInputs(target, tmpl);
  Scratch& s = scratch();
  const PlacementRect all{0, 0, target.cols - tmpl.cols + 1, target.rows - tmpl.rows + 1};
  similarityMap(target, tmpl, all, options.score, s);
  const Peak peak = findPeak(s.similarity, all, all.nx, all.ny);
  return resultOf(peak, distinctivenessOf(peak), all.nx, all.ny, options);
}

cv::Mat matchSimilarityMap(const cv::Mat& target, const cv::Mat& tmpl, MatchScore score) {
  checkInputs(target, tmpl);
  Scratch& s = scratch();
  const PlacementRect all{0, 0, target.cols - tmpl.cols + 1, target.rows - tmpl.rows + 1};
  similarityMap(target, tmpl, all, score, s);
  return cv::Mat(all.ny, all.nx, CV_64FC1, s.similarity.data()).clone();
}

MatchResult matchTemplateWide(const cv::Mat& target, const cv::Mat& tmpl,
                              const MatchOptions& options) {
  checkInputs(target, tmpl);
  constexpr int kMinCoarseTemplatePx = 12;  // below this a template holds too little to match
  constexpr int kRefineRadius = 2;          // +-px searched at each finer level
  // Pyramid levels 1.. (level 0 is the input): each halves the search range. Stop before the
  // template gets too small, or once the range is small enough for a direct search.
  // Kept per thread so that pyrDown reuses their buffers.
  thread_local std::vector<cv::Mat> targets, tmpls;
  auto targetAt = [&](int level) -> const cv::Mat& {
    return level == 0 ? target : targets[level - 1];
  };
  auto tmplAt = [&](int level) -> const cv::Mat& { return level == 0 ? tmpl : tmpls[level - 1]; };
  int coarsest = 0;
  for (;;) {
    const cv::Mat& g = targetAt(coarsest);
    const cv::Mat& t = tmplAt(coarsest);
    const int range = std::max(g.cols - t.cols, g.rows - t.rows) / 2;
    if (std::min((t.cols + 1) / 2, (t.rows + 1) / 2) < kMinCoarseTemplatePx ||
        range <= 4 * kRefineRadius) {
      break;
    }
    if (targets.size() <= static_cast<size_t>(coarsest)) {
      targets.resize(coarsest + 1);  // g and t are not used past here: resizing moves them
      tmpls.resize(coarsest + 1);
    }
    cv::pyrDown(targetAt(coarsest), targets[coarsest]);
    cv::pyrDown(tmplAt(coarsest), tmpls[coarsest]);
    ++coarsest;
  }

  Scratch& s = scratch();
  // Full search at the coarsest level. pyrDown's pixel i sits at the finer level's 2i, so a
  // placement x there is placement 2x one level finer.
  PlacementRect p{0, 0, targetAt(coarsest).cols - tmplAt(coarsest).cols + 1,
                  targetAt(coarsest).rows - tmplAt(coarsest).rows + 1};
  similarityMap(targetAt(coarsest), tmplAt(coarsest), p, options.score, s);
  Peak peak = findPeak(s.similarity, p, p.nx, p.ny);
  const double distinctiveness = distinctivenessOf(peak);
  if (coarsest == 0) return resultOf(peak, distinctiveness, p.nx, p.ny, options);

  int fullNx = 0, fullNy = 0;
  for (int level = coarsest - 1; level >= 0; --level) {
    const cv::Mat& g = targetAt(level);
    const cv::Mat& t = tmplAt(level);
    fullNx = g.cols - t.cols + 1;
    fullNy = g.rows - t.rows + 1;
    int cx = 2 * peak.x, cy = 2 * peak.y;
    // Re-centre while the peak sits on the refinement rect's edge inside the window (the
    // coarser level was off by more than the radius); a few steps at most.
    for (int attempt = 0; attempt < 4; ++attempt) {
      const int x0 = std::clamp(cx - kRefineRadius, 0, fullNx - 1);
      const int y0 = std::clamp(cy - kRefineRadius, 0, fullNy - 1);
      p = {x0, y0, std::min(cx + kRefineRadius, fullNx - 1) - x0 + 1,
           std::min(cy + kRefineRadius, fullNy - 1) - y0 + 1};
      similarityMap(g, t, p, options.score, s);
      peak = findPeak(s.similarity, p, fullNx, fullNy);
      const bool edgeX =
          (peak.x == p.x0 && p.x0 > 0) || (peak.x == p.x0 + p.nx - 1 && peak.x < fullNx - 1);
      const bool edgeY =
          (peak.y == p.y0 && p.y0 > 0) || (peak.y == p.y0 + p.ny - 1 && peak.y < fullNy - 1);
      if (!edgeX && !edgeY) break;
      cx = peak.x;
      cy = peak.y;
    }
  }
  return resultOf(peak, distinctiveness, fullNx, fullNy, options);
}

TemplateQuality assessTemplate(const cv::Mat& tmpl, const cv::Mat& targetAroundCapture,
                               MatchScore score) {
  checkInputs(targetAroundCapture, tmpl);
  TemplateQuality q;
  // Texture: central differences, (I(x+1) - I(x-1)) / 2, over the interior.
  if (tmpl.cols >= 3 && tmpl.rows >= 3) {
    double sum = 0;
    for (int y = 1; y < tmpl.rows - 1; ++y) {
      const uint8_t* up = tmpl.ptr<uint8_t>(y - 1);
      const uint8_t* row = tmpl.ptr<uint8_t>(y);
      const uint8_t* down = tmpl.ptr<uint8_t>(y + 1);
      int64_t rowSum = 0;  // 4 (gx^2 + gy^2), exact
      for (int x = 1; x < tmpl.cols - 1; ++x) {
        const int gx = row[x + 1] - row[x - 1], gy = down[x] - up[x];
        rowSum += gx * gx + gy * gy;
      }
      sum += static_cast<double>(rowSum);
    }
    q.texture = 0.25 * sum / ((tmpl.cols - 2.0) * (tmpl.rows - 2.0));
  }

  Scratch& s = scratch();
  const PlacementRect all{0, 0, targetAroundCapture.cols - tmpl.cols + 1,
                          targetAroundCapture.rows - tmpl.rows + 1};
  similarityMap(targetAroundCapture, tmpl, all, score, s);
  if (s.tmpl.scaledVariance() > 0) q.uniqueness = uniquenessOf(s.similarity, all, score);
  q.weakTexture = q.texture < kWeakTextureBelow;
  q.weakUniqueness = q.uniqueness < weakUniquenessBelow(score);
  return q;
}

namespace detail {
void setSimdEnabled(bool enabled) { gSimdEnabled.store(enabled, std::memory_order_relaxed); }
bool simdActive() { return useAvx2(); }
}  // namespace detail

}  // namespace vantage
