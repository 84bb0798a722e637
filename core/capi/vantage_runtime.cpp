// The C interface over FieldRuntime: every call catches what C++ throws and turns it into a
// code and a message for the calling thread (core/capi/vantage_runtime.h).
#include "core/capi/vantage_runtime.h"

#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <string>

#include "core/field/field_runtime.h"
#include "core/site/site_file.h"

struct vantage_runtime {
  std::unique_ptr<vantage::FieldRuntime> runtime;
};

static_assert(VANTAGE_FAULT_SENSOR_SILENT == vantage::kFaultSensorSilent);
static_assert(VANTAGE_FAULT_SENSOR_REJECTED == vantage::kFaultSensorRejected);
static_assert(VANTAGE_FAULT_CAMERA_SILENT == vantage::kFaultCameraSilent);
static_assert(VANTAGE_FAULT_FRAME_REFUSED == vantage::kFaultFrameRefused);

namespace {

using vantage::FieldInput;

thread_local std::string gLastError;

vantage_result fail(vantage_result code, std::string message) {
  try {
    gLastError = std::move(message);
  } catch (...) {  // no memory for the message: the code alone
  }
  return code;
}

vantage_result ok() {
  gLastError.clear();
  return VANTAGE_OK;
}

vantage_result codeOf(FieldInput verdict) {
  switch (verdict) {
    case FieldInput::kTaken:
      return VANTAGE_OK;
    case FieldInput::kInvalid:
      return VANTAGE_ERROR_INVALID_ARGUMENT;
    case FieldInput::kOutOfOrder:
      return VANTAGE_ERROR_OUT_OF_ORDER;
    case FieldInput::kWrongSize:
      return VANTAGE_ERROR_FRAME_SIZE;
  }
  return VANTAGE_ERROR_INTERNAL;
}

// Runs f, turning whatever it throws into VANTAGE_ERROR_INTERNAL with its message.
template <typename F>
vantage_result guarded(const char* function, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    return fail(VANTAGE_ERROR_INTERNAL, std::string(function) + ": out of memory");
  } catch (const std::exception& e) {
    return fail(VANTAGE_ERROR_INTERNAL, std::string(function) + ": " + e.what());
  } catch (...) {
    return fail(VANTAGE_ERROR_INTERNAL, std::string(function) + ": unknown failure");
  }
}

vantage_result nullArgument(const char* function, const char* what) {
  return fail(VANTAGE_ERROR_NULL_ARGUMENT, std::string(function) + ": " + what + " is NULL");
}

}  // namespace

extern "C" {

const char* vantage_runtime_version(void) { return VANTAGE_VERSION; }

const char* vantage_last_error(void) { return gLastError.c_str(); }

vantage_result vantage_runtime_open(const char* site_path, vantage_runtime** out) {
  const char* fn = "vantage_runtime_open";
  if (!out) return nullArgument(fn, "out");
  *out = nullptr;
  if (!site_path) return nullArgument(fn, "site_path");
  return guarded(fn, [&] {
    auto handle = std::make_unique<vantage_runtime>();
    try {
      handle->runtime = vantage::FieldRuntime::open(site_path);
    } catch (const vantage::SiteFileError& e) {
      return fail(VANTAGE_ERROR_SITE, e.what());
    } catch (const vantage::FieldRuntimeError& e) {
      return fail(VANTAGE_ERROR_SITE, e.what());
    }
    *out = handle.release();
    return ok();
  });
}

vantage_result vantage_runtime_frame_size(vantage_runtime* runtime, int32_t* width,
                                          int32_t* height) {
  const char* fn = "vantage_runtime_frame_size";
  if (!runtime) return nullArgument(fn, "runtime");
  if (!width || !height) return nullArgument(fn, !width ? "width" : "height");
  const vantage::CameraIntrinsics& k = runtime->runtime->site().camera;
  *width = k.width;
  *height = k.height;
  return ok();
}

vantage_result vantage_runtime_add_sensor_sample(vantage_runtime* runtime, int64_t t_ns, double qw,
                                                 double qx, double qy, double qz) {
  const char* fn = "vantage_runtime_add_sensor_sample";
  if (!runtime) return nullArgument(fn, "runtime");
  return guarded(fn, [&] {
    vantage::SensorSample s;
    s.tNs = t_ns;
    s.R_ST = vantage::Quat(qw, qx, qy, qz);  // not normalised here: the runtime checks the norm
    std::string why;
    const vantage_result code = codeOf(runtime->runtime->addSensorSample(s, &why));
    return code == VANTAGE_OK ? ok() : fail(code, why);
  });
}

vantage_result vantage_runtime_add_frame(vantage_runtime* runtime, const uint8_t* pixels,
                                         int32_t width, int32_t height, int32_t stride_bytes,
                                         int64_t t_ns) {
  const char* fn = "vantage_runtime_add_frame";
  if (!runtime) return nullArgument(fn, "runtime");
  if (!pixels) return nullArgument(fn, "pixels");
  if (width <= 0 || height <= 0 || stride_bytes < width) {
    return fail(VANTAGE_ERROR_INVALID_ARGUMENT,
                std::string(fn) + ": width " + std::to_string(width) + ", height " +
                    std::to_string(height) + " and stride_bytes " + std::to_string(stride_bytes) +
                    ": expected positive sizes and a stride of at least the width");
  }
  return guarded(fn, [&] {
    // The caller's memory, wrapped: FieldRuntime checks the size before it reads a pixel,
    // and copies the frame before this returns.
    const cv::Mat image(height, width, CV_8UC1, const_cast<uint8_t*>(pixels),
                        static_cast<size_t>(stride_bytes));
    std::string why;
    const vantage_result code = codeOf(runtime->runtime->addFrame(t_ns, image, &why));
    return code == VANTAGE_OK ? ok() : fail(code, why);
  });
}

vantage_result vantage_runtime_orientation(vantage_runtime* runtime, int64_t t_ns,
                                           double q_wxyz[4]) {
  const char* fn = "vantage_runtime_orientation";
  if (!runtime) return nullArgument(fn, "runtime");
  if (!q_wxyz) return nullArgument(fn, "q_wxyz");
  return guarded(fn, [&] {
    const std::optional<vantage::FieldPose> pose = runtime->runtime->poseAt(t_ns);
    if (!pose)
      return fail(VANTAGE_ERROR_NO_ORIENTATION,
                  std::string(fn) + ": no sensor sample yet, so no orientation");
    const vantage::Quat& q = pose->R_VW;
    q_wxyz[0] = q.w();
    q_wxyz[1] = q.x();
    q_wxyz[2] = q.y();
    q_wxyz[3] = q.z();
    return ok();
  });
}

vantage_result vantage_runtime_status(vantage_runtime* runtime, int64_t now_ns,
                                      vantage_status* out) {
  const char* fn = "vantage_runtime_status";
  if (!runtime) return nullArgument(fn, "runtime");
  if (!out) return nullArgument(fn, "out");
  return guarded(fn, [&] {
    const vantage::FieldStatus s = runtime->runtime->status(now_ns);
    vantage_status r{};
    r.landmarks_enabled = s.landmarksEnabled;
    r.landmarks_visible = s.landmarksVisible;
    r.landmarks_used = s.landmarksUsed;
    r.seconds_since_update = s.sinceUpdateSec ? *s.sinceUpdateSec : -1.0;
    r.correction_deg = s.correctionDeg;
    r.correction_azimuth_deg = s.correction.azimuthDeg;
    r.correction_pitch_deg = s.correction.pitchDeg;
    r.correction_roll_deg = s.correction.rollDeg;
    r.samples = s.samples;
    r.samples_refused = s.samplesRefused;
    r.frames = s.frames;
    r.frames_refused = s.framesRefused;
    r.frames_processed = s.framesProcessed;
    r.frames_dropped = s.framesDropped;
    r.updates = s.updates;
    r.faults = s.faults;
    *out = r;
    return ok();
  });
}

vantage_result vantage_runtime_flush(vantage_runtime* runtime) {
  const char* fn = "vantage_runtime_flush";
  if (!runtime) return nullArgument(fn, "runtime");
  return guarded(fn, [&] {
    runtime->runtime->flush();
    return ok();
  });
}

void vantage_runtime_close(vantage_runtime* runtime) {
  try {
    delete runtime;
  } catch (...) {  // a destructor that throws would end the process; nothing to report to
  }
}

}  // extern "C"
