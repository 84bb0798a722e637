// libFuzzer target for the project reader: parseProject on arbitrary bytes returns a Project
// or throws ProjectFileError; a project that loads also saves and loads back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/authoring/project_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vantage::Project project;
  try {
    project = vantage::parseProject(text, "fuzz.json");
  } catch (const vantage::ProjectFileError&) {
    return 0;
  }
  vantage::parseProject(vantage::serializeProject(project), "fuzz.json");
  return 0;
}
