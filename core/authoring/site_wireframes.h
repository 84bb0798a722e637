// The wireframe models of the open site (the project's and the site's), their vertices as
// the calibration assistant's known points, and their projection at an orientation.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/authoring/model_placement.h"
#include "core/site/site_document.h"
#include "core/vision/wireframe.h"

namespace vantage {

// A wireframe vertex as the assistant uses it: a point with a known world direction.
struct WireframeVertex {
  Vec3 pointW = Vec3::Zero();
  int pointId = 0;  // its index in vertices()
};

class SiteWireframes {
 public:
  // Loads the models; a model that does not load is listed in problems(). The site's camera
  // and viewpoint are read from `document`, which must outlive this object.
  SiteWireframes(const SiteDocument& document, const std::vector<PlacedModelFile>& files);

  // Draws these models instead (added, removed or placed anew): a file already loaded is
  // placed again without reading it. The vertices are numbered afresh.
  void setModels(const std::vector<PlacedModelFile>& files);
  const std::vector<PlacedModelFile>& files() const { return files_; }
  // Reads the file at `path` again (it was written anew) and draws the models afresh.
  void reloadFile(const std::string& path);

  // The models that loaded, placed in W (a file that did not load has none here).
  const std::vector<Wireframe>& models() const { return models_; }
  const std::vector<std::string>& problems() const { return problems_; }
  // The wireframe of files()[i] in its own coordinates, and why it did not load (then
  // null; "" when it did).
  const Wireframe* fileModel(size_t i) const;
  std::string fileProblem(size_t i) const;
  // The segments' end points, deduplicated to a millimetre.
  const std::vector<WireframeVertex>& vertices() const { return vertices_; }

  // The models drawn with the site's camera at its viewpoint with orientation R_VW.
  std::vector<Polyline2> polylinesAt(const Mat3& R_VW) const;
  // Where vertex `pointId` is drawn at R_VW; nullopt behind the camera.
  std::optional<Vec2> vertexPixel(int pointId, const Mat3& R_VW) const;

 private:
  const SiteDocument& document_;
  std::vector<PlacedModelFile> files_;
  // Every file read so far, by path.
  std::map<std::string, std::shared_ptr<const Wireframe>> loaded_;
  std::vector<std::shared_ptr<const Wireframe>> fileModels_;  // per files_, null: failed
  std::vector<std::string> fileProblems_;                     // per files_
  std::vector<Wireframe> models_;
  std::vector<std::string> problems_;
  std::vector<WireframeVertex> vertices_;
};

}  // namespace vantage
