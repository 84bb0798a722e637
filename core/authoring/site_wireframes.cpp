#include "core/authoring/site_wireframes.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <unordered_map>

namespace vantage {

SiteWireframes::SiteWireframes(const SiteDocument& document,
                               const std::vector<PlacedModelFile>& files)
    : document_(document) {
  setModels(files);
}

const Wireframe* SiteWireframes::fileModel(size_t i) const {
  return i < fileModels_.size() ? fileModels_[i].get() : nullptr;
}

std::string SiteWireframes::fileProblem(size_t i) const {
  return i < fileProblems_.size() ? fileProblems_[i] : std::string();
}

void SiteWireframes::reloadFile(const std::string& path) {
  loaded_.erase(path);
  setModels(std::vector<PlacedModelFile>(files_));
}

void SiteWireframes::setModels(const std::vector<PlacedModelFile>& files) {
  files_ = files;
  models_.clear();
  problems_.clear();
  vertices_.clear();
  fileModels_.clear();
  fileProblems_.clear();
  for (const PlacedModelFile& f : files_) {
    // A file that failed is tried again: the operator may have fixed it since.
    if (!loaded_.count(f.path)) {
      try {
        loaded_[f.path] = std::make_shared<const Wireframe>(loadWireframe(f.path));
      } catch (const std::exception& e) {
        problems_.push_back(e.what());
        fileProblems_.push_back(e.what());
        fileModels_.push_back(nullptr);
        continue;
      }
    }
    const auto it = loaded_.find(f.path);
    fileModels_.push_back(it->second);
    fileProblems_.emplace_back();
    models_.push_back(placeWireframe(*it->second, f.placement));
  }
  // Segment ends closer than kSameVertexM are one vertex. A grid of cells of that size finds
  // the candidates among the 27 cells around a point, so a model of 100k segments loads in
  // linear time (comparing with every vertex so far took minutes).
  constexpr double kSameVertexM = 1e-3;
  struct CellHash {
    size_t operator()(const std::array<int64_t, 3>& c) const {
      return static_cast<size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<int64_t, 3>, std::vector<int>, CellHash> cells;
  auto cellOf = [](const Vec3& p) {
    std::array<int64_t, 3> c{};
    for (int i = 0; i < 3; ++i) {
      const double q = std::clamp(std::floor(p[i] / kSameVertexM), -1e15, 1e15);
      c[static_cast<size_t>(i)] = static_cast<int64_t>(q);
    }
    return c;
  };
  for (const Wireframe& w : models_) {
    for (const WireframeSegment& seg : w.segments) {
      for (const Vec3& p : {seg.aW, seg.bW}) {
        const std::array<int64_t, 3> c = cellOf(p);
        bool known = false;
        for (int64_t dx = -1; dx <= 1 && !known; ++dx) {
          for (int64_t dy = -1; dy <= 1 && !known; ++dy) {
            for (int64_t dz = -1; dz <= 1 && !known; ++dz) {
              const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
              if (it == cells.end()) continue;
              for (int v : it->second) {
                if ((vertices_[static_cast<size_t>(v)].pointW - p).norm() < kSameVertexM) {
                  known = true;
                  break;
                }
              }
            }
          }
        }
        if (known) continue;
        const int id = static_cast<int>(vertices_.size());
        vertices_.push_back({p, id});
        cells[c].push_back(id);
      }
    }
  }
}

std::vector<Polyline2> SiteWireframes::polylinesAt(const Mat3& R_VW) const {
  std::vector<Polyline2> out;
  const Site& site = document_.site();
  const PinholeCamera camera(site.camera);
  for (const Wireframe& w : models_) {
    std::vector<Polyline2> p = projectWireframe(w, camera, R_VW, site.viewpointW);
    out.insert(out.end(), std::make_move_iterator(p.begin()), std::make_move_iterator(p.end()));
  }
  return out;
}

std::optional<Vec2> SiteWireframes::vertexPixel(int pointId, const Mat3& R_VW) const {
  assert(pointId >= 0 && static_cast<size_t>(pointId) < vertices_.size());
  const Site& site = document_.site();
  const Projection p =
      PinholeCamera(site.camera)
          .project(R_VW * (vertices_[static_cast<size_t>(pointId)].pointW - site.viewpointW));
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  return p.pixel;
}

}  // namespace vantage
