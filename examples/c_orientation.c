/* A C application on the installed field runtime, through its C interface only
 * (core/capi/vantage_runtime.h): what an engine's plug-in does with its camera's pixel
 * buffers and its IMU's samples. Opens a site, feeds a recording's sensor.csv and its
 * frames as raw 8-bit grey buffers, prints the corrected orientation and the status.
 *
 *   c_orientation SITE RECORDING FRAMES.gray
 *
 * FRAMES.gray holds the recording's frames one after the other, width x height bytes each
 * (python_orientation.py --write-gray makes it), the times in RECORDING/frames.csv.
 * Build: cc c_orientation.c $(pkg-config --cflags --libs vantage-runtime) */
#include <core/capi/vantage_runtime.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check(vantage_result r, const char* what) {
  if (r == VANTAGE_OK) return 1;
  fprintf(stderr, "%s: error %d: %s\n", what, (int)r, vantage_last_error());
  return 0;
}

/* The next "t_ns,qw,qx,qy,qz,..." row of sensor.csv; 0 at the end. */
static int readSample(FILE* f, long long* t, double q[4]) {
  char line[512];
  if (!fgets(line, sizeof line, f)) return 0;
  return sscanf(line, "%lld,%lf,%lf,%lf,%lf", t, &q[0], &q[1], &q[2], &q[3]) == 5;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s SITE RECORDING FRAMES.gray\n", argv[0]);
    return 2;
  }
  char path[4096];
  vantage_runtime* rt = NULL;
  if (!check(vantage_runtime_open(argv[1], &rt), "vantage_runtime_open")) return 1;
  printf("vantage runtime %s\n", vantage_runtime_version());

  snprintf(path, sizeof path, "%s/sensor.csv", argv[2]);
  FILE* sensor = fopen(path, "r");
  snprintf(path, sizeof path, "%s/frames.csv", argv[2]);
  FILE* framesCsv = fopen(path, "r");
  FILE* pixels = fopen(argv[3], "rb");
  if (!sensor || !framesCsv || !pixels) {
    fprintf(stderr, "cannot open the recording's files\n");
    return 1;
  }
  char header[512];
  if (!fgets(header, sizeof header, sensor) || !fgets(header, sizeof header, framesCsv)) return 1;

  int32_t width = 0, height = 0;
  if (!check(vantage_runtime_frame_size(rt, &width, &height), "frame_size")) return 1;
  const size_t frameBytes = (size_t)width * (size_t)height;
  unsigned char* frame = malloc(frameBytes);
  if (!frame) return 1;
  long long sampleT = 0, frameT = 0, first = -1;
  double q[4];
  int haveSample = readSample(sensor, &sampleT, q);
  int index = 0, frames = 0;
  while (fscanf(framesCsv, "%d,%lld", &index, &frameT) == 2) {
    if (fread(frame, 1, frameBytes, pixels) != frameBytes) break;
    if (first < 0) first = frameT;
    /* The samples up to the frame's time, then the frame: as they would arrive. */
    while (haveSample && sampleT <= frameT) {
      if (!check(vantage_runtime_add_sensor_sample(rt, sampleT, q[0], q[1], q[2], q[3]),
                 "add_sensor_sample"))
        return 1;
      haveSample = readSample(sensor, &sampleT, q);
    }
    vantage_runtime_flush(rt); /* offline: every frame matched */
    if (!check(vantage_runtime_add_frame(rt, frame, width, height, width, frameT), "add_frame"))
      return 1;
    vantage_runtime_flush(rt);
    ++frames;

    double r[4];
    if (frames % 15 == 0 && vantage_runtime_orientation(rt, frameT, r) == VANTAGE_OK) {
      /* Azimuth of R_VW (docs/conventions.md): atan2(R(2,0), R(2,2)). */
      const double r20 = 2 * (r[1] * r[3] - r[0] * r[2]);
      const double r22 = 1 - 2 * (r[1] * r[1] + r[2] * r[2]);
      printf("t %6.3f s  q_wxyz %.6f %.6f %.6f %.6f  azimuth %.3f deg\n", (frameT - first) * 1e-9,
             r[0], r[1], r[2], r[3], atan2(r20, r22) * 180.0 / 3.14159265358979323846);
    }
  }
  vantage_status s;
  if (!check(vantage_runtime_status(rt, frameT, &s), "status")) return 1;
  printf(
      "%d frames: %lld matched, %lld updates; landmarks used %d of %d; correction %.3f deg; "
      "faults 0x%x\n",
      frames, (long long)s.frames_processed, (long long)s.updates, s.landmarks_used,
      s.landmarks_enabled, s.correction_deg, s.faults);
  fclose(sensor);
  fclose(framesCsv);
  fclose(pixels);
  free(frame);
  vantage_runtime_close(rt);
  return s.updates > 0 ? 0 : 1;
}
