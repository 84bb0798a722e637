// libFuzzer target for the recording reader: each input is split at its first line "---"
// into meta.json and sensor.csv of a two-frame recording (frames and truth fixed) and opened;
// Recording::open returns a Recording or throws RecordingError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "core/io/recording.h"

namespace fs = std::filesystem;

namespace {

// A valid recording written once; each input replaces two of its files. Held by a pointer
// that is never freed, so the exit handler that removes it cannot outlive the path.
const fs::path& recording() {
  static const fs::path* dir = [] {
    std::string tmpl = fs::temp_directory_path().string() + "/vantage-fuzz-rec-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
    auto* d = new fs::path(fs::path(tmpl) / "rec");
    vantage::RecordingMeta meta;
    meta.camera = vantage::CameraIntrinsics::fromFov(32, 24, 50.0);
    meta.source = "fuzz";
    vantage::RecordingWriter writer(d->string(), meta);
    for (int i = 0; i < 2; ++i) {
      writer.addSensor({i * 33'000'000LL, vantage::Quat::Identity()});
      writer.addFrame(i * 33'000'000LL, cv::Mat(24, 32, CV_8UC1, cv::Scalar(40 * i)));
    }
    writer.finish();
    std::atexit([] { fs::remove_all(recording().parent_path()); });
    return d;
  }();
  return *dir;
}

void writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t cut = input.find("\n---\n");
  writeFile(recording() / "meta.json", input.substr(0, cut));
  writeFile(recording() / "sensor.csv", cut == std::string::npos ? "" : input.substr(cut + 5));
  for (const bool allowIncomplete : {false, true}) {
    try {
      vantage::RecordingOpenOptions options;
      options.allowIncomplete = allowIncomplete;
      vantage::Recording::open(recording().string(), options);
    } catch (const vantage::RecordingError&) {
    }
  }
  return 0;
}
