#include "core/authoring/model_placement.h"

#include <cmath>

namespace vantage {

namespace {

struct UnitRow {
  LengthUnit unit;
  const char* name;
  double metres;
};
constexpr UnitRow kUnits[] = {{LengthUnit::kMetre, "m", 1.0},
                              {LengthUnit::kCentimetre, "cm", 0.01},
                              {LengthUnit::kMillimetre, "mm", 0.001},
                              {LengthUnit::kFoot, "ft", 0.3048},
                              {LengthUnit::kInch, "in", 0.0254}};

// A_up: the file's axes to W's (y up).
Mat3 upToW(UpAxis up) {
  Mat3 A = Mat3::Identity();
  if (up == UpAxis::kZ) A << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return A;
}

}  // namespace

const char* lengthUnitName(LengthUnit unit) {
  for (const UnitRow& r : kUnits)
    if (r.unit == unit) return r.name;
  return "m";
}

double metresPerUnit(LengthUnit unit) {
  for (const UnitRow& r : kUnits)
    if (r.unit == unit) return r.metres;
  return 1.0;
}

std::optional<LengthUnit> lengthUnitNamed(const std::string& name) {
  for (const UnitRow& r : kUnits)
    if (name == r.name) return r.unit;
  return std::nullopt;
}

std::vector<std::string> lengthUnitNames() {
  std::vector<std::string> names;
  for (const UnitRow& r : kUnits) names.emplace_back(r.name);
  return names;
}

const char* upAxisName(UpAxis axis) { return axis == UpAxis::kZ ? "z" : "y"; }

std::optional<UpAxis> upAxisNamed(const std::string& name) {
  if (name == "y") return UpAxis::kY;
  if (name == "z") return UpAxis::kZ;
  return std::nullopt;
}

bool ModelPlacement::isIdentity() const { return *this == ModelPlacement{}; }

std::string ModelPlacement::check() const {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(positionM[i]))
      return "position_m[" + std::to_string(i) + "] is not a finite number";
  if (!std::isfinite(azimuthDeg)) return "azimuth_deg is not a finite number";
  if (!std::isfinite(pitchDeg)) return "pitch_deg is not a finite number";
  if (!std::isfinite(rollDeg)) return "roll_deg is not a finite number";
  return "";
}

Vec3 ModelPlacement::toWorld(const Vec3& pFile) const {
  const Mat3 R_MW = fromEuler(rollDeg, pitchDeg, azimuthDeg);
  return positionM + R_MW.transpose() * (upToW(up) * (metresPerUnit(units) * pFile));
}

Vec3 ModelPlacement::toFile(const Vec3& pW) const {
  const Mat3 R_MW = fromEuler(rollDeg, pitchDeg, azimuthDeg);
  return upToW(up).transpose() * (R_MW * (pW - positionM)) / metresPerUnit(units);
}

bool ModelPlacement::operator==(const ModelPlacement& o) const {
  return units == o.units && up == o.up && positionM == o.positionM && azimuthDeg == o.azimuthDeg &&
         pitchDeg == o.pitchDeg && rollDeg == o.rollDeg;
}

Wireframe placeWireframe(const Wireframe& file, const ModelPlacement& placement) {
  if (placement.isIdentity()) return file;
  Wireframe out;
  out.name = file.name;
  out.segments.reserve(file.segments.size());
  const Mat3 M =
      fromEuler(placement.rollDeg, placement.pitchDeg, placement.azimuthDeg).transpose() *
      upToW(placement.up) * metresPerUnit(placement.units);
  for (const WireframeSegment& s : file.segments)
    out.segments.push_back({placement.positionM + M * s.aW, placement.positionM + M * s.bW});
  return out;
}

}  // namespace vantage
