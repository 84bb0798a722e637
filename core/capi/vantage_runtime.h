/* The field runtime's C interface (docs/field-runtime.md, "The C interface"): open a site,
 * hand in the sensor's samples and the camera's frames as they arrive, ask for the corrected
 * orientation at any time. For engines with a foreign-function interface (Unity P/Invoke,
 * Godot GDExtension, Python ctypes): plain C types, no callbacks, nothing to free but the
 * handle. No C++ exception crosses it.
 *
 * Every function returns VANTAGE_OK (0) or an error code; vantage_last_error() then says
 * what went wrong, in one line, for the calling thread. A handle may be used from several
 * threads at once (a sensor thread and a camera thread); calls are serialised inside.
 *
 * Times are integer nanoseconds on one clock, the caller's, shared by samples, frames and
 * the times asked for. Quaternions are Hamilton, (w, x, y, z), unit norm. Orientations are
 * R_VW, world to camera (passive: p_V = R_VW p_W), the rotation of a renderer's view
 * matrix; the world is the site's (y up, docs/conventions.md).
 */
#ifndef VANTAGE_CAPI_VANTAGE_RUNTIME_H
#define VANTAGE_CAPI_VANTAGE_RUNTIME_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VANTAGE_RUNTIME_API_VERSION 1

typedef enum vantage_result {
  VANTAGE_OK = 0,
  VANTAGE_ERROR_NULL_ARGUMENT = 1, /* a handle or pointer argument was NULL */
  VANTAGE_ERROR_INVALID_ARGUMENT =
      2,                          /* a value that cannot be: NaN, non-unit quaternion, bad stride */
  VANTAGE_ERROR_SITE = 3,         /* the site file cannot be read or cannot drive the runtime */
  VANTAGE_ERROR_OUT_OF_ORDER = 4, /* a sample or frame not after the previous one */
  VANTAGE_ERROR_FRAME_SIZE = 5,   /* a frame not of the site camera's size */
  VANTAGE_ERROR_NO_ORIENTATION = 6, /* no sensor sample yet */
  VANTAGE_ERROR_INTERNAL = 7        /* out of memory or another failure inside */
} vantage_result;

/* Fault bits of vantage_status.faults, named as in the pose line (docs/field-runtime.md):
 * SENSOR_SILENT   sensor_silent    no sample within 0.2 s of the time asked
 * SENSOR_REJECTED sensor_rejected  a sample was refused in the last second
 * CAMERA_SILENT   camera_silent    no frame within 1 s of the time asked
 * FRAME_REFUSED   frame_refused    a frame was refused in the last second */
#define VANTAGE_FAULT_SENSOR_SILENT 0x01u
#define VANTAGE_FAULT_SENSOR_REJECTED 0x02u
#define VANTAGE_FAULT_CAMERA_SILENT 0x04u
#define VANTAGE_FAULT_FRAME_REFUSED 0x20u

typedef struct vantage_runtime vantage_runtime;

typedef struct vantage_status {
  int32_t landmarks_enabled;
  int32_t landmarks_visible; /* in the newest frame matched */
  int32_t landmarks_used;    /* reliable and not outliers, in the newest frame matched */
  double
      seconds_since_update; /* since the newest frame that updated the correction; -1: none yet */
  double correction_deg;    /* the size of the drift correction, degrees */
  double
      correction_azimuth_deg; /* its azimuth, pitch and roll offsets (paper mode: azimuth only) */
  double correction_pitch_deg;
  double correction_roll_deg;
  int64_t samples; /* taken */
  int64_t samples_refused;
  int64_t frames; /* taken */
  int64_t frames_refused;
  int64_t frames_processed; /* matched */
  int64_t frames_dropped;   /* replaced by a newer frame before matching */
  int64_t updates;
  uint32_t faults; /* VANTAGE_FAULT_* bits */
} vantage_status;

/* The library's version, "0.1.0". */
const char* vantage_runtime_version(void);

/* The message of the newest failed call on this thread ("" when none); valid until the
 * thread's next call. */
const char* vantage_last_error(void);

/* Opens a site file (calibrated, with landmarks; docs/site-format.md) and starts the
 * matcher's thread. On success *out is a handle for vantage_runtime_close; on failure *out
 * is NULL and the message names the file and what is wrong with it. */
vantage_result vantage_runtime_open(const char* site_path, vantage_runtime** out);

/* The frame size the site's camera gives, which vantage_runtime_add_frame expects. */
vantage_result vantage_runtime_frame_size(vantage_runtime* runtime, int32_t* width,
                                          int32_t* height);

/* One sensor sample: R_ST (the sensor body in its reference frame, paper eq. 4) at t_ns,
 * in increasing time. Normalised when within 1e-3 of unit norm, else refused. */
vantage_result vantage_runtime_add_sensor_sample(vantage_runtime* runtime, int64_t t_ns, double qw,
                                                 double qx, double qy, double qz);

/* One camera frame taken at t_ns: 8-bit grey, width x height pixels, rows stride_bytes
 * apart (>= width), of the site camera's size. The pixels are copied before it returns.
 * Frames arriving while the matcher is busy replace the one waiting (none queue up). */
vantage_result vantage_runtime_add_frame(vantage_runtime* runtime, const uint8_t* pixels,
                                         int32_t width, int32_t height, int32_t stride_bytes,
                                         int64_t t_ns);

/* The corrected orientation R_VW at t_ns as q_wxyz[4] (w >= 0): interpolated between
 * samples, predicted past the newest one with the sensor's angular rate (at most 0.1 s
 * ahead, then held). */
vantage_result vantage_runtime_orientation(vantage_runtime* runtime, int64_t t_ns,
                                           double q_wxyz[4]);

/* The state as of now_ns (on the inputs' clock: fault timeouts and seconds_since_update are
 * measured to it). */
vantage_result vantage_runtime_status(vantage_runtime* runtime, int64_t now_ns,
                                      vantage_status* out);

/* Waits until the frames handed in so far have been matched: for offline use and tests,
 * where frames come faster than real time. */
vantage_result vantage_runtime_flush(vantage_runtime* runtime);

/* Stops the matcher's thread and frees the handle; NULL is allowed. */
void vantage_runtime_close(vantage_runtime* runtime);

#ifdef __cplusplus
}
#endif

#endif /* VANTAGE_CAPI_VANTAGE_RUNTIME_H */
