#include "core/vision/wireframe.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/util/base64.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("vantage_wireframe_test_" + std::to_string(static_cast<long>(getpid())) + "_" +
               name)) {
    fs::create_directories(path_ / "site");
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  // Files of the model live in site/, so that "../" leaves the model's folder.
  std::string file(const std::string& name) const { return (path_ / "site" / name).string(); }
  std::string outside(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A one-mesh glTF document: positions (float VEC3) and optional uint16 indices in one
// buffer, the buffer embedded unless bufferUri is given.
struct GltfBuilder {
  std::vector<float> positions;
  std::vector<uint16_t> indices;
  int mode = 4;
  json nodes = json::array({json{{"mesh", 0}}});
  bool withPosition = true;

  std::vector<uint8_t> bytes() const {
    std::vector<uint8_t> out(positions.size() * 4 + indices.size() * 2);
    std::memcpy(out.data(), positions.data(), positions.size() * 4);
    if (!indices.empty()) {
      std::memcpy(out.data() + positions.size() * 4, indices.data(), indices.size() * 2);
    }
    return out;
  }
  json document(const std::string& bufferUri = "") const {
    const auto data = bytes();
    json prim = {{"attributes", json::object()}, {"mode", mode}};
    if (withPosition) prim["attributes"]["POSITION"] = 0;
    json accessors = json::array({json{{"bufferView", 0},
                                       {"componentType", 5126},
                                       {"count", positions.size() / 3},
                                       {"type", "VEC3"}}});
    json views = json::array({json{{"buffer", 0}, {"byteLength", positions.size() * 4}}});
    if (!indices.empty()) {
      prim["indices"] = 1;
      accessors.push_back(json{{"bufferView", 1},
                               {"componentType", 5123},
                               {"count", indices.size()},
                               {"type", "SCALAR"}});
      views.push_back(json{
          {"buffer", 0}, {"byteOffset", positions.size() * 4}, {"byteLength", indices.size() * 2}});
    }
    json buffer = {{"byteLength", data.size()}};
    buffer["uri"] = bufferUri.empty() ? "data:application/octet-stream;base64," + base64Encode(data)
                                      : bufferUri;
    std::vector<int> rootNodes;
    std::vector<char> isChild(nodes.size(), 0);
    for (const auto& n : nodes) {
      if (n.contains("children")) {
        for (int c : n["children"]) isChild[c] = 1;
      }
    }
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (!isChild[i]) rootNodes.push_back(static_cast<int>(i));
    }
    return json{
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", json::array({json{{"nodes", rootNodes}}})},
        {"nodes", nodes},
        {"meshes", json::array({json{{"name", "test"}, {"primitives", json::array({prim})}}})},
        {"accessors", accessors},
        {"bufferViews", views},
        {"buffers", json::array({buffer})}};
  }
  void save(const std::string& path) const { writeText(path, document().dump()); }
  // GLB: 12-byte header, JSON chunk, BIN chunk.
  void saveGlb(const std::string& path) const {
    json doc = document();
    doc["buffers"][0].erase("uri");
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    auto bin = bytes();
    while (bin.size() % 4) bin.push_back(0);
    std::string out;
    auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    out += "glTF";
    u32(2);
    u32(static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<uint32_t>(text.size()));
    u32(0x4E4F534Au);
    out += text;
    u32(static_cast<uint32_t>(bin.size()));
    u32(0x004E4942u);
    out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
    writeText(path, out);
  }
};

// A unit cube at the origin, flat-shaded: four vertices of its own per face.
GltfBuilder flatShadedCube() {
  GltfBuilder b;
  const int faces[6][4][3] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
      {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};
  for (int f = 0; f < 6; ++f) {
    const uint16_t base = static_cast<uint16_t>(b.positions.size() / 3);
    for (int k = 0; k < 4; ++k) {
      for (int c = 0; c < 3; ++c) b.positions.push_back(static_cast<float>(faces[f][k][c]));
    }
    for (int k : {0, 1, 2, 0, 2, 3}) b.indices.push_back(static_cast<uint16_t>(base + k));
  }
  return b;
}

bool sameSegment(const WireframeSegment& s, const Vec3& a, const Vec3& b, double tol = 1e-6) {
  return ((s.aW - a).norm() < tol && (s.bW - b).norm() < tol) ||
         ((s.aW - b).norm() < tol && (s.bW - a).norm() < tol);
}

TEST(Wireframe, SaveLoadRoundTrip) {
  ScratchDir dir("roundtrip");
  Wireframe w;
  w.name = "rooftop";
  for (int i = 0; i < 50; ++i) {
    w.segments.push_back(
        {Vec3(i * 1.25, -3.5 + i, 400.0 - i * 7.0), Vec3(-i * 0.5, 12.0 + 0.1 * i, -250.0 + i)});
  }
  saveWireframeGltf(w, dir.file("w.gltf"));
  const Wireframe back = loadWireframe(dir.file("w.gltf"));
  EXPECT_EQ(back.name, "rooftop");
  ASSERT_EQ(back.segments.size(), w.segments.size());
  for (size_t i = 0; i < w.segments.size(); ++i) {
    EXPECT_TRUE(sameSegment(back.segments[i], w.segments[i].aW, w.segments[i].bW, 1e-4)) << i;
  }
  // Saved over: atomic replacement keeps the previous file as a backup.
  saveWireframeGltf(Wireframe{"empty", {}}, dir.file("w.gltf"));
  EXPECT_TRUE(loadWireframe(dir.file("w.gltf")).segments.empty());
  EXPECT_EQ(loadWireframe(dir.file("w.gltf.bak")).segments.size(), 50u);
}

TEST(Wireframe, FlatShadedCubeGivesItsTwelveEdges) {
  ScratchDir dir("cube");
  const GltfBuilder cube = flatShadedCube();
  for (const std::string name : {"cube.gltf", "cube.glb"}) {
    if (name == "cube.gltf") {
      cube.save(dir.file(name));
    } else {
      cube.saveGlb(dir.file(name));
    }
    const Wireframe w = loadWireframe(dir.file(name));
    ASSERT_EQ(w.segments.size(), 12u) << name;
    for (const auto& s : w.segments) {
      EXPECT_NEAR((s.aW - s.bW).norm(), 1.0, 1e-9);
      // An edge of the unit cube: two coordinates shared, each 0 or 1.
      int shared = 0;
      for (int c = 0; c < 3; ++c) {
        if (s.aW[c] == s.bW[c]) {
          ++shared;
          EXPECT_TRUE(s.aW[c] == 0.0 || s.aW[c] == 1.0);
        }
      }
      EXPECT_EQ(shared, 2);
    }
  }
}

TEST(Wireframe, SubdividedPlaneGivesOnlyItsBoundary) {
  // A 4 x 3 m plane of 8 x 6 quads, every quad with its own four vertices.
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 6; ++j) {
      const int base = static_cast<int>(vertices.size());
      vertices.push_back(Vec3(0.5 * i, 0, 0.5 * j));
      vertices.push_back(Vec3(0.5 * (i + 1), 0, 0.5 * j));
      vertices.push_back(Vec3(0.5 * (i + 1), 0, 0.5 * (j + 1)));
      vertices.push_back(Vec3(0.5 * i, 0, 0.5 * (j + 1)));
      triangles.push_back({base, base + 2, base + 1});
      triangles.push_back({base, base + 3, base + 2});
    }
  }
  const auto edges = featureEdges(vertices, triangles);
  ASSERT_EQ(edges.size(), 4u);
  const Vec3 c00(0, 0, 0), c10(4, 0, 0), c11(4, 0, 3), c01(0, 0, 3);
  for (const auto& [a, b] : {std::pair{c00, c10}, {c10, c11}, {c11, c01}, {c01, c00}}) {
    int found = 0;
    for (const auto& e : edges) found += sameSegment(e, a, b);
    EXPECT_EQ(found, 1);
  }
}

TEST(Wireframe, CreaseAngleDecidesInteriorEdges) {
  // Two unit squares folded by 40 deg along the z axis: the fold is a feature at 30 deg,
  // not at 50 deg; the boundary always is.
  const double fold = degToRad(40.0);
  const std::vector<Vec3> v = {Vec3(0, 0, 0),
                               Vec3(0, 0, 1),
                               Vec3(-1, 0, 0),
                               Vec3(-1, 0, 1),
                               Vec3(std::cos(fold), std::sin(fold), 0),
                               Vec3(std::cos(fold), std::sin(fold), 1)};
  const std::vector<std::array<int, 3>> t = {{0, 1, 3}, {0, 3, 2}, {0, 4, 5}, {0, 5, 1}};
  const auto at30 = featureEdges(v, t, 30.0);
  const auto at50 = featureEdges(v, t, 50.0);
  auto hasFold = [&](const std::vector<WireframeSegment>& e) {
    for (const auto& s : e) {
      if (sameSegment(s, v[0], v[1])) return true;
    }
    return false;
  };
  EXPECT_TRUE(hasFold(at30));
  EXPECT_FALSE(hasFold(at50));
  EXPECT_EQ(at50.size(), 6u);  // the outline
  EXPECT_EQ(at30.size(), 7u);  // and the fold
}

TEST(Wireframe, NodeTransformsAreApplied) {
  ScratchDir dir("nodes");
  GltfBuilder b;
  b.mode = 1;  // LINES
  b.positions = {0, 0, 0, 1, 0, 0};
  // Root: translation (10, 0, 0); child: rotation +90 deg about y (x -> -z), scale 2;
  // grandchild: a matrix translating by (0, 5, 0) and holding the mesh.
  const double s = std::sqrt(0.5);
  b.nodes = json::array(
      {json{{"translation", {10, 0, 0}}, {"children", {1}}},
       json{{"rotation", {0, s, 0, s}}, {"scale", {2, 2, 2}}, {"children", {2}}},
       json{{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 5, 0, 1}}, {"mesh", 0}}});
  b.save(dir.file("n.gltf"));
  const Wireframe w = loadWireframe(dir.file("n.gltf"));
  ASSERT_EQ(w.segments.size(), 1u);
  // Point p -> 10x + R (2 (p + 5y)): (0,0,0) -> (10, 10, 0); (1,0,0) -> (10, 10, -2).
  EXPECT_TRUE(sameSegment(w.segments[0], Vec3(10, 10, 0), Vec3(10, 10, -2), 1e-9))
      << w.segments[0].aW.transpose() << " / " << w.segments[0].bW.transpose();
}

void expectError(const std::string& path, const std::vector<std::string>& words) {
  try {
    loadWireframe(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const WireframeError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    for (const auto& w : words) EXPECT_THAT(e.what(), HasSubstr(w));
  }
}

// A node chain thousands deep is walked without recursion: the mesh at its end gets every
// translation on the way.
TEST(Wireframe, ADeepNodeChainLoadsWithAllItsTransforms) {
  ScratchDir dir("chain");
  GltfBuilder b;
  b.mode = 1;  // LINES
  b.positions = {0, 0, 0, 1, 0, 0};
  const int depth = 5000;
  b.nodes = json::array();
  for (int i = 0; i < depth; ++i) {
    json n = {{"translation", {0, 0.5, 0}}};
    if (i + 1 < depth) n["children"] = {i + 1};
    if (i + 1 == depth) n["mesh"] = 0;
    b.nodes.push_back(n);
  }
  b.save(dir.file("chain.gltf"));
  const Wireframe w = loadWireframe(dir.file("chain.gltf"));
  ASSERT_EQ(w.segments.size(), 1u);
  EXPECT_TRUE(sameSegment(w.segments[0], Vec3(0, 2500, 0), Vec3(1, 2500, 0), 1e-6))
      << w.segments[0].aW.transpose();
}

// glTF nodes have one parent: a shared child, a cycle or a graph whose paths double at each
// level (2^40 of them from a 40-node file) is refused at once, naming the node.
TEST(Wireframe, SharedChildrenAndCyclesAreRefused) {
  ScratchDir dir("graphs");
  GltfBuilder b;
  b.mode = 1;
  b.positions = {0, 0, 0, 1, 0, 0};
  b.nodes = json::array({json{{"children", {2}}}, json{{"children", {2}}}, json{{"mesh", 0}}});
  b.save(dir.file("shared.gltf"));
  expectError(dir.file("shared.gltf"), {"nodes[2]", "reached twice"});

  b.nodes = json::array();
  for (int i = 0; i < 40; ++i) {
    b.nodes.push_back(i + 1 < 40 ? json{{"children", {i + 1, i + 1}}} : json{{"mesh", 0}});
  }
  b.save(dir.file("doubling.gltf"));
  expectError(dir.file("doubling.gltf"), {"reached twice"});

  json cycle = b.document();
  cycle["nodes"] = json::array({json{{"children", {1}}}, json{{"children", {0}}, {"mesh", 0}}});
  cycle["scenes"] = json::array({json{{"nodes", {0}}}});
  writeText(dir.file("cycle.gltf"), cycle.dump());
  expectError(dir.file("cycle.gltf"), {"nodes[0]", "reached twice"});
}

// JSON nested 100k deep (in extras, where tinygltf would recurse) is refused before any glTF
// parsing, with where it went too deep.
TEST(Wireframe, DeeplyNestedJsonIsRefusedBeforeParsing) {
  ScratchDir dir("deep");
  std::string text = flatShadedCube().document().dump();
  const int depth = 100000;
  text.insert(text.size() - 1, ",\"extras\":" + std::string(depth, '[') + std::string(depth, ']'));
  writeText(dir.file("deep.gltf"), text);
  expectError(dir.file("deep.gltf"), {"nested deeper than 64 levels", "/extras/0/0"});
}

TEST(Wireframe, LineStripAndLoop) {
  ScratchDir dir("strip");
  GltfBuilder b;
  b.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0};
  b.mode = 3;
  b.save(dir.file("strip.gltf"));
  EXPECT_EQ(loadWireframe(dir.file("strip.gltf")).segments.size(), 2u);
  b.mode = 2;
  b.save(dir.file("loop.gltf"));
  const auto loop = loadWireframe(dir.file("loop.gltf")).segments;
  ASSERT_EQ(loop.size(), 3u);
  EXPECT_TRUE(sameSegment(loop[2], Vec3(1, 1, 0), Vec3(0, 0, 0)));
}

TEST(Wireframe, ExternalBufferInsideTheFolderLoads) {
  ScratchDir dir("external");
  GltfBuilder b = flatShadedCube();
  const auto data = b.bytes();
  fs::create_directories(fs::path(dir.file("bin")));
  writeText(dir.file("bin/cube.bin"), std::string(data.begin(), data.end()));
  writeText(dir.file("cube.gltf"), b.document("bin/cube.bin").dump());
  EXPECT_EQ(loadWireframe(dir.file("cube.gltf")).segments.size(), 12u);
}

TEST(Wireframe, MalformedInputsAreRejectedWithTheirPlace) {
  ScratchDir dir("malformed");
  GltfBuilder cube = flatShadedCube();

  cube.saveGlb(dir.file("good.glb"));
  std::ifstream in(dir.file("good.glb"), std::ios::binary);
  const std::string glb((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  writeText(dir.file("truncated.glb"), glb.substr(0, glb.size() - 40));
  expectError(dir.file("truncated.glb"), {"truncated"});
  writeText(dir.file("header.glb"), glb.substr(0, 10));
  expectError(dir.file("header.glb"), {"truncated"});
  // Cut anywhere, or with a byte flipped anywhere: a WireframeError, or a model, never a crash.
  for (size_t n = 0; n < glb.size(); n += 3) {
    writeText(dir.file("cut.glb"), glb.substr(0, n));
    EXPECT_THROW(loadWireframe(dir.file("cut.glb")), WireframeError) << n;
    std::string flipped = glb;
    flipped[n] = static_cast<char>(flipped[n] ^ 0x5a);
    writeText(dir.file("flipped.glb"), flipped);
    try {
      loadWireframe(dir.file("flipped.glb"));
    } catch (const WireframeError&) {
    }
  }

  GltfBuilder noPosition = cube;
  noPosition.withPosition = false;
  noPosition.save(dir.file("nopos.gltf"));
  expectError(dir.file("nopos.gltf"), {"meshes[0].primitives[0]", "POSITION accessor missing"});

  GltfBuilder badIndex = cube;
  badIndex.indices[7] = 99;
  badIndex.save(dir.file("index.gltf"));
  expectError(dir.file("index.gltf"), {"meshes[0].primitives[0]", "index 99", "out of range"});

  GltfBuilder nan = cube;
  nan.positions[4] = std::numeric_limits<float>::quiet_NaN();
  nan.save(dir.file("nan.gltf"));
  expectError(dir.file("nan.gltf"), {"meshes[0].primitives[0]", "vertex 1", "not finite"});

  GltfBuilder points = cube;
  points.mode = 0;
  points.save(dir.file("points.gltf"));
  expectError(dir.file("points.gltf"), {"meshes[0].primitives[0]", "unsupported mode POINTS"});

  json wrongType = cube.document();
  wrongType["accessors"][0]["type"] = "VEC2";
  writeText(dir.file("type.gltf"), wrongType.dump());
  expectError(dir.file("type.gltf"), {"POSITION", "accessors[0]", "expected VEC3", "got VEC2"});

  json shortView = cube.document();
  shortView["accessors"][0]["count"] = 1000;
  writeText(dir.file("count.gltf"), shortView.dump());
  expectError(dir.file("count.gltf"), {"accessors[0]", "run past the end"});

  // Without a bufferView an accessor is zeros of its count: a huge count is refused, not
  // allocated.
  json zeros = cube.document();
  zeros["accessors"][0].erase("bufferView");
  zeros["accessors"][0]["count"] = 1000000000000;
  writeText(dir.file("zeros.gltf"), zeros.dump());
  expectError(dir.file("zeros.gltf"), {"accessors[0]", "count 1000000000000", "more than"});

  json badMesh = cube.document();
  badMesh["nodes"][0]["mesh"] = 3;
  writeText(dir.file("mesh.gltf"), badMesh.dump());
  expectError(dir.file("mesh.gltf"), {"nodes[0]", "mesh 3 out of range"});

  // External buffers: the file exists outside the model's folder, and must not be read.
  const auto data = cube.bytes();
  writeText(dir.outside("secret.bin"), std::string(data.begin(), data.end()));
  writeText(dir.file("escape.gltf"), cube.document("../secret.bin").dump());
  expectError(dir.file("escape.gltf"), {"buffers[0]", "outside the model's folder"});
  writeText(dir.file("escape2.gltf"), cube.document("%2e%2e/secret.bin").dump());
  expectError(dir.file("escape2.gltf"), {"buffers[0]", "outside the model's folder"});
  writeText(dir.file("absolute.gltf"), cube.document(dir.outside("secret.bin")).dump());
  expectError(dir.file("absolute.gltf"), {"buffers[0]", "not allowed"});
  writeText(dir.file("scheme.gltf"), cube.document("file:///etc/passwd").dump());
  expectError(dir.file("scheme.gltf"), {"buffers[0]", "not allowed"});
  fs::create_symlink(dir.outside("secret.bin"), dir.file("link.bin"));
  writeText(dir.file("link.gltf"), cube.document("link.bin").dump());
  expectError(dir.file("link.gltf"), {"buffers[0]", "outside the model's folder"});

  json oldVersion = cube.document();
  oldVersion["asset"]["version"] = "1.0";
  writeText(dir.file("version.gltf"), oldVersion.dump());
  expectError(dir.file("version.gltf"), {"asset.version", "1.0", "only glTF 2.x"});

  writeText(dir.file("json.gltf"), "{\"asset\": ");
  expectError(dir.file("json.gltf"), {"invalid JSON"});
  expectError(dir.file("missing.gltf"), {"no such file"});
}

// Projection: world points built from known pixels land back on those pixels.
class Projection : public ::testing::Test {
 protected:
  Projection() : camera_(intrinsics()) {}
  static CameraIntrinsics intrinsics() {
    CameraIntrinsics k = CameraIntrinsics::paperCamera();
    k.distortion.k1 = -0.25;
    k.distortion.k2 = 0.08;
    k.distortion.p1 = 0.001;
    return k;
  }
  // The world point at `distance` seen at `pixel`.
  Vec3 worldAt(const Vec2& pixel, double distance) const {
    return viewpoint_ + R_VW_.transpose() * (camera_.backProject(pixel) * distance);
  }
  // Distance of a pixel's ray from the plane through the viewpoint and two world points.
  double offPlane(const Vec2& pixel, const Vec3& aW, const Vec3& bW) const {
    const Vec3 n = (R_VW_ * (aW - viewpoint_)).cross(R_VW_ * (bW - viewpoint_)).normalized();
    return std::abs(n.dot(camera_.backProject(pixel)));
  }
  PinholeCamera camera_;
  Mat3 R_VW_ = fromEuler(8.0, -12.0, 35.0);
  Vec3 viewpoint_ = Vec3(3.0, 1.7, -2.0);
};

TEST_F(Projection, SegmentEndsLandOnTheirPixels) {
  const Vec2 p(40.5, 30.25), q(600.0, 60.75);
  Wireframe w{"w", {{worldAt(p, 120.0), worldAt(q, 300.0)}}};
  const auto lines = projectWireframe(w, camera_, R_VW_, viewpoint_, 4.0, 32.0);
  ASSERT_EQ(lines.size(), 1u);
  const auto& pts = lines[0].pointsPx;
  EXPECT_LT((pts.front() - p).norm(), 1e-6);
  EXPECT_LT((pts.back() - q).norm(), 1e-6);
  EXPECT_GT(pts.size(), 140u);  // 560 px long, at most 4 px a step
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_LT(offPlane(pts[i], w.segments[0].aW, w.segments[0].bW), 1e-9) << i;
    if (i > 0) {
      EXPECT_LE((pts[i] - pts[i - 1]).norm(), 4.0 + 1e-9);
    }
  }
  // Distortion bends the line: the middle leaves the chord between the ends.
  const Vec2 mid = pts[pts.size() / 2];
  const Vec2 d = (q - p).normalized();
  EXPECT_GT(std::abs(d.x() * (mid - p).y() - d.y() * (mid - p).x()), 2.0);
}

TEST_F(Projection, SegmentPassingBehindIsClippedAtTheNearPlane) {
  // From the image centre at 50 m to a point 80 m behind the camera.
  const Vec2 p(319.5, 239.5);
  const Vec3 behindW = viewpoint_ + R_VW_.transpose() * Vec3(30.0, -10.0, 80.0);
  Wireframe w{"w", {{worldAt(p, 50.0), behindW}}};
  const auto lines = projectWireframe(w, camera_, R_VW_, viewpoint_, 8.0, 64.0);
  ASSERT_EQ(lines.size(), 1u);
  const auto& pts = lines[0].pointsPx;
  EXPECT_LT((pts.front() - p).norm(), 1e-6);
  for (const Vec2& px : pts) {
    ASSERT_TRUE(px.allFinite());
    EXPECT_TRUE(camera_.isInside(px, -64.0 - 1e-6)) << px.transpose();
    EXPECT_LT(offPlane(px, w.segments[0].aW, w.segments[0].bW), 1e-7);
  }
  // It runs to the margin (toward the vanishing direction of the part in front).
  const Vec2 end = pts.back();
  const bool onMargin = std::abs(end.x() + 64.5) < 1e-6 || std::abs(end.x() - 703.5) < 1e-6 ||
                        std::abs(end.y() + 64.5) < 1e-6 || std::abs(end.y() - 543.5) < 1e-6;
  EXPECT_TRUE(onMargin) << end.transpose();

  // Entirely behind, or beside the image: nothing.
  Wireframe behind{"b", {{behindW, viewpoint_ + R_VW_.transpose() * Vec3(-5.0, 2.0, 40.0)}}};
  EXPECT_TRUE(projectWireframe(behind, camera_, R_VW_, viewpoint_).empty());
  Wireframe beside{"s",
                   {{viewpoint_ + R_VW_.transpose() * Vec3(100.0, 0.0, -10.0),
                     viewpoint_ + R_VW_.transpose() * Vec3(100.0, 30.0, -12.0)}}};
  EXPECT_TRUE(projectWireframe(beside, camera_, R_VW_, viewpoint_).empty());
}

TEST_F(Projection, SegmentLeavingAndReenteringIsCutAtTheMargin) {
  // Across the image from far left to far right: one piece, its ends on the margin.
  Wireframe w{"w",
              {{viewpoint_ + R_VW_.transpose() * Vec3(-150.0, 5.0, -100.0),
                viewpoint_ + R_VW_.transpose() * Vec3(170.0, -3.0, -100.0)}}};
  const auto lines = projectWireframe(w, camera_, R_VW_, viewpoint_, 8.0, 10.0);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NEAR(lines[0].pointsPx.front().x(), -10.5, 1e-6);
  EXPECT_NEAR(lines[0].pointsPx.back().x(), 649.5, 1e-6);
}

}  // namespace
}  // namespace vantage
