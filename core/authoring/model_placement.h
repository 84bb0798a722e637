// Where a wireframe model file sits in the site's world frame W (docs/project-format.md,
// "models"): the length unit of its coordinates, its up axis, and a rigid placement. glTF
// files are metres and y up by the standard; CAD and GIS exports are often millimetres or
// feet and z up. A point p of the file lands in W at
//   p_W = positionM + R_MW^T A_up (metresPerUnit(units) p),
// A_up the identity for a y-up file and (x, y, z) -> (x, z, -y) for a z-up one (both
// right-handed), and R_MW = Rz(roll) Rx(pitch) Ry(azimuth) as for a camera
// (docs/conventions.md): a model with azimuth +10 deg is turned 10 deg to the left
// (counter-clockwise seen from above) about its position.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/math/rotation.h"
#include "core/vision/wireframe.h"

namespace vantage {

enum class LengthUnit { kMetre, kCentimetre, kMillimetre, kFoot, kInch };
enum class UpAxis { kY, kZ };

// "m", "cm", "mm", "ft", "in"; the factor to metres.
const char* lengthUnitName(LengthUnit unit);
double metresPerUnit(LengthUnit unit);
std::optional<LengthUnit> lengthUnitNamed(const std::string& name);
std::vector<std::string> lengthUnitNames();
// "y", "z".
const char* upAxisName(UpAxis axis);
std::optional<UpAxis> upAxisNamed(const std::string& name);

struct ModelPlacement {
  LengthUnit units = LengthUnit::kMetre;
  UpAxis up = UpAxis::kY;
  Vec3 positionM = Vec3::Zero();  // where the file's origin lands in W, metres
  double azimuthDeg = 0.0;        // the model's turn in W (see above)
  double pitchDeg = 0.0;
  double rollDeg = 0.0;

  bool isIdentity() const;  // metres, y up, not moved: the file's coordinates are W's
  // Empty when usable, else what is wrong ("position_m[1] is not finite").
  std::string check() const;
  // A point of the file in W, and a point of W in the file's coordinates (its units, its
  // axes): the inverse.
  Vec3 toWorld(const Vec3& pFile) const;
  Vec3 toFile(const Vec3& pW) const;
  bool operator==(const ModelPlacement& o) const;
  bool operator!=(const ModelPlacement& o) const { return !(*this == o); }
};

// A model file to draw (an absolute path) and where it sits in W.
struct PlacedModelFile {
  std::string path;
  ModelPlacement placement;
  bool operator==(const PlacedModelFile& o) const {
    return path == o.path && placement == o.placement;
  }
};

// The wireframe with every segment placed in W.
Wireframe placeWireframe(const Wireframe& file, const ModelPlacement& placement);

}  // namespace vantage
