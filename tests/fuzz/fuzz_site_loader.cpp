// libFuzzer target for the site loader: parseSite on arbitrary bytes either returns a Site or
// throws SiteFileError. Anything else escaping (another exception, a crash, a leak, undefined
// behaviour, a timeout) is a bug. A site that loads must also save and load back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/site/site_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vantage::Site site;
  try {
    site = vantage::parseSite(text, "");
  } catch (const vantage::SiteFileError&) {
    return 0;
  }
  // Not caught: a loaded site that cannot be written and read back is a bug too.
  vantage::parseSite(vantage::serializeSite(site), "");
  return 0;
}
