// The site file (docs/site-format.md, docs/site.schema.json): one self-contained JSON
// document holding a Site, the contract between the authoring tool and the field runtime.
//
// Loading is safe on any input: a file that is not a valid site, whether broken or hostile,
// gives a SiteFileError listing every problem found with its JSON Pointer (RFC 6901), never
// a crash, an unbounded allocation or an access outside the site's folder. Saving is atomic
// (core/util/atomic_file.h) and only ever writes a file that loads back.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/site/site.h"
#include "core/util/atomic_file.h"

namespace vantage {

// The format version this code writes, and the newest one it reads in full. Files with the
// same major version and a newer minor are read (keys this reader does not know are
// ignored); a newer major version is refused; version 0.9 is migrated.
constexpr int kSiteFormatMajor = 1;
constexpr int kSiteFormatMinor = 1;  // 1.1 added site.authored_with
constexpr const char* kSiteFormatVersion = "1.1";

// What a site file may hold; anything beyond is refused before it costs memory or time.
namespace site_limits {
constexpr size_t kMaxFileBytes = size_t{64} << 20;   // refused before reading it all
constexpr int kMaxNestingDepth = 32;                 // of JSON arrays and objects
constexpr size_t kMaxJsonValues = 200000;            // ~45 per landmark in practice
constexpr size_t kMaxStringBytes = size_t{2} << 20;  // any string, before field limits
constexpr size_t kMaxKeyBytes = 256;
constexpr int kMaxLandmarks = 1000;
constexpr int kMaxModels = 256;
constexpr int kMinTemplateSizePx = 4;
constexpr int kMaxTemplateSizePx = 256;
constexpr size_t kMaxPngBytes = size_t{1} << 20;  // one template's PNG
constexpr size_t kMaxNameBytes = 256;             // site name, landmark label, generator
constexpr size_t kMaxNotesBytes = 65536;
constexpr size_t kMaxMethodBytes = 4096;
constexpr size_t kMaxPathBytes = 1024;
constexpr int kMaxImageSidePx = 16384;
constexpr int kMaxSearchHalfSizePx = 128;  // m, n
constexpr int kMaxReacquireHalfRangePx = 1024;
constexpr size_t kMaxProblems = 100;  // reported; more are summarised in one last line
}  // namespace site_limits

// Tolerances of the redundant fields written for people and other tools.
constexpr double kSiteUnitTolerance = 1e-6;      // |direction_c0|, |R_VW quaternion|
constexpr double kSiteAngleToleranceDeg = 1e-3;  // azimuth_deg, elevation_deg
constexpr double kSiteMatrixTolerance = 1e-6;    // R_VS against the calibration angles

// One thing wrong with a site file: where, as a JSON Pointer into the document ("" is the
// whole document, "/landmarks/3/template" the template of the fourth landmark), and what.
struct SiteProblem {
  std::string pointer;
  std::string message;
  // "/landmarks/3/template: expected 50x50, got 49x50"; just the message at the root.
  std::string toString() const;
  bool operator==(const SiteProblem& o) const {
    return pointer == o.pointer && message == o.message;
  }
};

// A site file that cannot be loaded (or a Site that cannot be saved). what() is one line per
// problem, each prefixed with the file's path when there is one.
class SiteFileError : public std::runtime_error {
 public:
  SiteFileError(std::string file, std::vector<SiteProblem> problems);
  const std::string& file() const { return file_; }  // empty for text and Site objects
  const std::vector<SiteProblem>& problems() const { return problems_; }

 private:
  std::string file_;
  std::vector<SiteProblem> problems_;
};

// Reads and checks a site file. Model paths are checked against the file's folder (they must
// stay inside it, symbolic links included); the model files themselves are not read.
Site loadSite(const std::string& path);

// The same for a document already in memory; siteDir is the folder model paths are relative
// to ("" skips the checks that need the file system).
Site parseSite(const std::string& jsonText, const std::string& siteDir);

// Everything loadSite checks, plus that each model file exists inside the site's folder and
// has its recorded SHA-256. Empty when the site is valid; for `vantage-site validate`.
std::vector<SiteProblem> validateSite(const std::string& path);

// The document for a site (version 1.0, pretty-printed, keys in a fixed order, doubles with
// the shortest digits that read back to the same value). Throws SiteFileError when the site
// would not load back: a template of the wrong size or type, a non-finite number, an invalid
// option, a model path that leaves the folder... (pointers refer to the would-be document).
std::string serializeSite(const Site& site);

// Writes serializeSite(site) to path atomically, keeping the previous file as path.bak
// (unless options say otherwise). Model paths are checked against path's folder first.
// Throws SiteFileError for a site that would not load back (nothing is written then), and
// std::system_error when the file cannot be written (the previous file is then untouched).
void saveSite(const Site& site, const std::string& path);
void saveSite(const Site& site, const std::string& path, const AtomicWriteOptions& options);

}  // namespace vantage
