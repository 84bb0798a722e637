// libFuzzer target for the glTF loader: each input is written as a model file in a private
// folder and loaded; loadWireframe returns a Wireframe or throws WireframeError, and never
// reads outside that folder.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/vision/wireframe.h"

namespace {

// The scratch folder, made once. Held by a pointer that is never freed, so the exit handler
// that removes the folder cannot run after the path's destructor.
const std::string& folder() {
  static const std::string* dir = [] {
    std::string tmpl =
        std::filesystem::temp_directory_path().string() + "/vantage-fuzz-gltf-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
    auto* path = new std::string(tmpl);
    std::atexit([] { std::filesystem::remove_all(folder()); });
    return path;
  }();
  return *dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = folder() + (glb ? "/model.glb" : "/model.gltf");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    vantage::loadWireframe(path);
  } catch (const vantage::WireframeError&) {
  }
  std::filesystem::remove(path);
  return 0;
}
