#include "core/authoring/site_wireframes.h"

#include <gtest/gtest.h>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

// A lattice of n x n points 1 m apart, each joined to its right and upper neighbour: 2n(n-1)
// segments sharing n^2 end points.
Wireframe lattice(int n) {
  Wireframe w;
  w.name = "lattice";
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Vec3 p(i, j, -100.0);
      if (i + 1 < n) w.segments.push_back({p, Vec3(i + 1, j, -100.0)});
      if (j + 1 < n) w.segments.push_back({p, Vec3(i, j + 1, -100.0)});
    }
  }
  return w;
}

// A model of ~100k segments (the size that took 92 s with the pairwise comparison): every
// shared end point becomes one vertex, with ids in the order they first appear.
TEST(SiteWireframes, SharedEndPointsOfALargeModelAreOneVertexEach) {
  test::TempDir dir;
  const int n = 224;
  Wireframe w = lattice(n);
  ASSERT_GT(w.segments.size(), 99000u);
  // Ends within a millimetre are the same vertex; 2 mm apart they are not.
  w.segments.push_back({Vec3(0.0004, 0.0003, -100.0), Vec3(0.5, 0.5, -100.0)});
  w.segments.push_back({Vec3(0.002, 0.0, -100.0), Vec3(0.5, 0.5, -100.0)});
  const std::string path = (dir / "lattice.gltf").string();
  saveWireframeGltf(w, path);

  const SiteDocument document;
  const SiteWireframes wireframes(document, {{path, {}}});
  ASSERT_TRUE(wireframes.problems().empty()) << wireframes.problems().front();
  const std::vector<WireframeVertex>& v = wireframes.vertices();
  ASSERT_EQ(v.size(), static_cast<size_t>(n * n + 2));  // + (0.5, 0.5) and (0.002, 0)
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i].pointId, static_cast<int>(i));
  for (size_t i = 0; i < v.size(); ++i) {
    for (size_t k = i + 1; k < std::min(v.size(), i + 300); ++k)
      ASSERT_GE((v[i].pointW - v[k].pointW).norm(), 1e-3) << i << " " << k;
  }
  EXPECT_TRUE((v.front().pointW - Vec3(0, 0, -100)).norm() < 1e-9);
}

}  // namespace
}  // namespace vantage
