#include "core/vision/wireframe.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "core/util/atomic_file.h"
#include "core/util/base64.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/confined_path.h"
#include "core/util/message_text.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using Mat4 = Eigen::Matrix4d;

// ---------------------------------------------------------------------------------------
// File access confined to the model's folder. Site models come from the field: a buffer
// URI must not reach other files of the machine ("../../etc/passwd", "/home/...", "file:").

// Models and their buffers are read whole; a model is not a video.
constexpr size_t kMaxModelBytes = size_t{256} << 20;

// The glTF JSON's limits: deeper than any real model, and well below what would exhaust the
// stack of a recursive reader (tinygltf's own parser recurses).
JsonLimits gltfJsonLimits() {
  JsonLimits l;
  l.maxBytes = kMaxModelBytes;
  l.maxDepth = 64;
  l.maxValues = 20000000;
  l.maxStringBytes = kMaxModelBytes;  // data: URIs hold whole buffers
  return l;
}

struct ConfinedFs {
  fs::path folder;  // canonical
};

bool confinedFileExists(const std::string& path, void* user) {
  const auto* confined = static_cast<const ConfinedFs*>(user);
  std::error_code ec;
  return isInsideFolder(confined->folder, path) && fs::is_regular_file(path, ec);
}

std::string confinedExpandPath(const std::string& path, void*) { return path; }

bool confinedReadFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                      void* user) {
  if (!confinedFileExists(path, user)) {
    if (err) *err += "refusing to read " + inQuotes(path) + ": not a file in the model's folder";
    return false;
  }
  try {
    const std::string bytes = readFileBounded(path, kMaxModelBytes);
    out->assign(bytes.begin(), bytes.end());
  } catch (const FileReadError& e) {
    if (err) *err += e.what();
    return false;
  }
  return true;
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not allowed while loading a model";
  return false;
}

// Images are never needed for a wireframe: accept them undecoded.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

std::string percentDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// Every buffer and image URI must be a data: URI or a relative path to a file in the
// model's folder. Checked on the JSON before tinygltf follows any of them.
void checkUris(const nlohmann::json& doc, const fs::path& folderCanonical,
               const std::string& file) {
  for (const char* kind : {"buffers", "images"}) {
    const auto it = doc.find(kind);
    if (it == doc.end() || !it->is_array()) continue;
    for (size_t i = 0; i < it->size(); ++i) {
      const auto& obj = (*it)[i];
      if (!obj.is_object() || !obj.contains("uri") || !obj["uri"].is_string()) continue;
      const std::string uri = obj["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      const std::string where =
          file + ": " + kind + "[" + std::to_string(i) + "]: URI " + inQuotes(uri) + " ";
      const std::string decoded = percentDecode(uri);
      const size_t colon = decoded.find(':');
      const size_t slash = decoded.find_first_of("/\\");
      if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) {
        throw WireframeError(where + "is not allowed: only data: URIs and relative paths");
      }
      if (decoded.empty() || decoded[0] == '/' || decoded[0] == '\\') {
        throw WireframeError(where + "is not allowed: only data: URIs and relative paths");
      }
      if (!isInsideFolder(folderCanonical, folderCanonical / decoded)) {
        throw WireframeError(where + "points outside the model's folder");
      }
    }
  }
}

// The JSON of a .gltf or .glb, after the GLB container checks tinygltf reports tersely.
nlohmann::json readJsonPart(const std::vector<unsigned char>& bytes, bool binary,
                            const std::string& file) {
  std::string text;
  if (binary) {
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, bytes.data() + at, 4);
      return v;
    };
    if (bytes.size() < 20) {
      throw WireframeError(file + ": truncated GLB: " + std::to_string(bytes.size()) +
                           " bytes, shorter than the 20-byte header");
    }
    if (std::memcmp(bytes.data(), "glTF", 4) != 0) {
      throw WireframeError(file + ": not a GLB file (no 'glTF' magic)");
    }
    if (u32(4) != 2) {
      throw WireframeError(file + ": GLB version " + std::to_string(u32(4)) + ", expected 2");
    }
    if (u32(8) > bytes.size()) {
      throw WireframeError(file + ": truncated GLB: header says " + std::to_string(u32(8)) +
                           " bytes, file has " + std::to_string(bytes.size()));
    }
    const uint32_t jsonLength = u32(12);
    if (u32(16) != 0x4E4F534Au) throw WireframeError(file + ": GLB: first chunk is not JSON");
    if (size_t{20} + jsonLength > bytes.size()) {
      throw WireframeError(file + ": truncated GLB: JSON chunk of " + std::to_string(jsonLength) +
                           " bytes runs past the end of the file");
    }
    text.assign(reinterpret_cast<const char*>(bytes.data()) + 20, jsonLength);
  } else {
    text.assign(bytes.begin(), bytes.end());
  }
  JsonProblem problem;
  std::optional<nlohmann::json> doc = parseJsonBounded(text, gltfJsonLimits(), &problem);
  if (!doc) {
    std::string what = problem.message;
    if (what.rfind("invalid JSON: ", 0) != 0) what = "invalid JSON: " + what;
    if (!problem.pointer.empty()) what += " (at " + problem.pointer + ")";
    throw WireframeError(file + ": " + what);
  }
  if (!doc->is_object()) throw WireframeError(file + ": the glTF JSON is not an object");
  const auto asset = doc->find("asset");
  const nlohmann::json* version =
      asset != doc->end() && asset->is_object() && asset->contains("version") ? &(*asset)["version"]
                                                                              : nullptr;
  if (!version || !version->is_string() || version->get<std::string>().rfind("2.", 0) != 0) {
    throw WireframeError(file + ": asset.version " +
                         (version ? inQuotes(version->dump()) : std::string("missing")) +
                         ": only glTF 2.x is read");
  }
  return std::move(*doc);
}

// ---------------------------------------------------------------------------------------
// Accessors, checked against their buffers before anything is read.

size_t componentBytes(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

std::string componentName(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
      return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT";
    default:
      return "component type " + std::to_string(componentType);
  }
}

std::string typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "type " + std::to_string(type);
  }
}

constexpr size_t kMaxAccessorElements = size_t{1} << 24;

struct ElementsView {
  const unsigned char* data = nullptr;  // null: all zeros (accessor without bufferView)
  size_t stride = 0;
  size_t count = 0;
};

ElementsView viewAccessor(const tinygltf::Model& model, int index, int expectedType,
                          const std::vector<int>& allowedComponents, const std::string& where) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
    throw WireframeError(where + "accessor " + std::to_string(index) + " out of range (" +
                         std::to_string(model.accessors.size()) + " accessors)");
  }
  const auto& acc = model.accessors[index];
  const std::string at = where + "accessors[" + std::to_string(index) + "]: ";
  if (acc.type != expectedType || std::find(allowedComponents.begin(), allowedComponents.end(),
                                            acc.componentType) == allowedComponents.end()) {
    std::string allowed;
    for (int c : allowedComponents) allowed += (allowed.empty() ? "" : "/") + componentName(c);
    throw WireframeError(at + "expected " + typeName(expectedType) + " of " + allowed + ", got " +
                         typeName(acc.type) + " of " + componentName(acc.componentType));
  }
  if (acc.sparse.isSparse) throw WireframeError(at + "sparse accessors are not supported");
  // An accessor without a bufferView is all zeros of any count the file claims: bound it
  // before anything is allocated for it (a model of 16 M vertices is far past any site's).
  if (acc.count > kMaxAccessorElements) {
    throw WireframeError(at + "count " + std::to_string(acc.count) + " is more than " +
                         std::to_string(kMaxAccessorElements) + " elements");
  }
  ElementsView view;
  view.count = acc.count;
  const size_t elementBytes =
      componentBytes(acc.componentType) * (expectedType == TINYGLTF_TYPE_VEC3 ? 3 : 1);
  if (acc.bufferView < 0) return view;
  if (acc.bufferView >= static_cast<int>(model.bufferViews.size())) {
    throw WireframeError(at + "bufferView " + std::to_string(acc.bufferView) + " out of range");
  }
  const auto& bv = model.bufferViews[acc.bufferView];
  const std::string bvAt = at + "bufferViews[" + std::to_string(acc.bufferView) + "]: ";
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size())) {
    throw WireframeError(bvAt + "buffer " + std::to_string(bv.buffer) + " out of range");
  }
  const auto& buffer = model.buffers[bv.buffer].data;
  if (bv.byteOffset > buffer.size() || bv.byteLength > buffer.size() - bv.byteOffset) {
    throw WireframeError(bvAt + "bytes " + std::to_string(bv.byteOffset) + "+" +
                         std::to_string(bv.byteLength) + " run past the end of buffer " +
                         std::to_string(bv.buffer) + " (" + std::to_string(buffer.size()) +
                         " bytes)");
  }
  view.stride = bv.byteStride == 0 ? elementBytes : bv.byteStride;
  if (view.stride < elementBytes) {
    throw WireframeError(bvAt + "byteStride " + std::to_string(bv.byteStride) +
                         " is smaller than an element (" + std::to_string(elementBytes) + ")");
  }
  if (acc.count > 0) {
    const size_t maxCount = std::numeric_limits<size_t>::max() / view.stride;
    const bool fits =
        acc.count - 1 < maxCount && acc.byteOffset <= bv.byteLength &&
        (acc.count - 1) * view.stride + elementBytes <= bv.byteLength - acc.byteOffset;
    if (!fits) {
      throw WireframeError(at + std::to_string(acc.count) +
                           " elements run past the end of their bufferView");
    }
  }
  view.data = buffer.data() + bv.byteOffset + acc.byteOffset;
  return view;
}

std::vector<Vec3> readPositions(const tinygltf::Model& model, int index, const std::string& where) {
  const ElementsView view = viewAccessor(model, index, TINYGLTF_TYPE_VEC3,
                                         {TINYGLTF_COMPONENT_TYPE_FLOAT}, where + "POSITION ");
  std::vector<Vec3> out(view.count, Vec3::Zero());
  if (!view.data) return out;
  for (size_t i = 0; i < view.count; ++i) {
    float xyz[3];
    std::memcpy(xyz, view.data + i * view.stride, sizeof xyz);
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
      throw WireframeError(where + "POSITION of vertex " + std::to_string(i) +
                           " is not finite (NaN or infinity)");
    }
    out[i] = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  return out;
}

std::vector<uint32_t> readIndices(const tinygltf::Model& model, int index, size_t vertexCount,
                                  const std::string& where) {
  const ElementsView view =
      viewAccessor(model, index, TINYGLTF_TYPE_SCALAR,
                   {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT},
                   where + "indices ");
  const size_t bytes = componentBytes(model.accessors[index].componentType);
  std::vector<uint32_t> out(view.count, 0);
  for (size_t i = 0; view.data && i < view.count; ++i) {
    const unsigned char* p = view.data + i * view.stride;
    if (bytes == 1) {
      out[i] = p[0];
    } else if (bytes == 2) {
      uint16_t v;
      std::memcpy(&v, p, 2);
      out[i] = v;
    } else {
      std::memcpy(&out[i], p, 4);
    }
    if (out[i] >= vertexCount) {
      throw WireframeError(where + "index " + std::to_string(out[i]) + " at position " +
                           std::to_string(i) + " out of range (" + std::to_string(vertexCount) +
                           " vertices)");
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Scene traversal.

Mat4 localTransform(const tinygltf::Node& node, const std::string& where) {
  Mat4 m = Mat4::Identity();
  auto finite = [&](const std::vector<double>& v, size_t n, const char* field) {
    if (v.empty()) return false;
    if (v.size() != n) {
      throw WireframeError(where + field + " has " + std::to_string(v.size()) +
                           " numbers, expected " + std::to_string(n));
    }
    for (double x : v) {
      if (!std::isfinite(x)) throw WireframeError(where + field + " is not finite");
    }
    return true;
  };
  if (finite(node.matrix, 16, "matrix")) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[c * 4 + r];  // column-major
    }
    return m;
  }
  Mat4 t = Mat4::Identity(), r = Mat4::Identity(), s = Mat4::Identity();
  if (finite(node.translation, 3, "translation")) {
    t.block<3, 1>(0, 3) = Vec3(node.translation[0], node.translation[1], node.translation[2]);
  }
  if (finite(node.rotation, 4, "rotation")) {
    // glTF stores (x, y, z, w), an active rotation of the node's content.
    Quat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (q.norm() < 1e-9) throw WireframeError(where + "rotation is a zero quaternion");
    r.block<3, 3>(0, 0) = q.normalized().toRotationMatrix();
  }
  if (finite(node.scale, 3, "scale")) {
    s.diagonal().head<3>() = Vec3(node.scale[0], node.scale[1], node.scale[2]);
  }
  return t * r * s;
}

struct Collected {
  std::vector<WireframeSegment> lines;
  std::vector<Vec3> triangleVertices;
  std::vector<std::array<int, 3>> triangles;
};

std::string modeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES:
      return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN:
      return "TRIANGLE_FAN";
    default:
      return std::to_string(mode);
  }
}

void collectPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const Mat4& toWorld, const std::string& where, Collected& out) {
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) throw WireframeError(where + "POSITION accessor missing");
  std::vector<Vec3> vertices = readPositions(model, pos->second, where);
  for (Vec3& v : vertices) v = (toWorld * v.homogeneous()).hnormalized();
  std::vector<uint32_t> idx;
  if (prim.indices >= 0) {
    idx = readIndices(model, prim.indices, vertices.size(), where);
  } else {
    idx.resize(vertices.size());
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<uint32_t>(i);
  }
  const size_t n = idx.size();
  auto line = [&](uint32_t a, uint32_t b) {
    if (vertices[a] != vertices[b]) out.lines.push_back({vertices[a], vertices[b]});
  };
  const int base = static_cast<int>(out.triangleVertices.size());
  auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
    out.triangles.push_back(
        {base + static_cast<int>(a), base + static_cast<int>(b), base + static_cast<int>(c)});
  };
  switch (prim.mode) {
    case TINYGLTF_MODE_LINE:
      if (n % 2 != 0) {
        throw WireframeError(where + "LINES with an odd number of vertices (" + std::to_string(n) +
                             ")");
      }
      for (size_t i = 0; i + 1 < n; i += 2) line(idx[i], idx[i + 1]);
      return;
    case TINYGLTF_MODE_LINE_STRIP:
    case TINYGLTF_MODE_LINE_LOOP:
      for (size_t i = 0; i + 1 < n; ++i) line(idx[i], idx[i + 1]);
      if (prim.mode == TINYGLTF_MODE_LINE_LOOP && n > 2) line(idx[n - 1], idx[0]);
      return;
    case TINYGLTF_MODE_TRIANGLES:
      if (n % 3 != 0) {
        throw WireframeError(where + "TRIANGLES with a vertex count (" + std::to_string(n) +
                             ") that is not a multiple of 3");
      }
      for (size_t i = 0; i + 2 < n; i += 3) triangle(idx[i], idx[i + 1], idx[i + 2]);
      break;
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      for (size_t i = 0; i + 2 < n; ++i) {
        if (i % 2 == 0) {
          triangle(idx[i], idx[i + 1], idx[i + 2]);
        } else {
          triangle(idx[i + 1], idx[i], idx[i + 2]);  // keep the winding
        }
      }
      break;
    case TINYGLTF_MODE_TRIANGLE_FAN:
      for (size_t i = 1; i + 1 < n; ++i) triangle(idx[0], idx[i], idx[i + 1]);
      break;
    default:
      throw WireframeError(where + "unsupported mode " + modeName(prim.mode) +
                           " (only lines and triangles)");
  }
  out.triangleVertices.insert(out.triangleVertices.end(), vertices.begin(), vertices.end());
}

// Walks the node trees from `roots` without recursion (a chain thousands deep must not
// exhaust the stack), in depth-first order, each node once: glTF nodes have one parent at
// most, so a node reached twice is a cycle or a shared child, and refused (sharing would also
// let a small file expand into exponentially many paths).
void collectNodes(const tinygltf::Model& model, const std::vector<int>& roots,
                  const std::string& file, Collected& out) {
  const int count = static_cast<int>(model.nodes.size());
  std::vector<char> reached(model.nodes.size(), 0);
  struct Pending {
    int index;
    Mat4 parent;
  };
  std::vector<Pending> stack;
  for (auto r = roots.rbegin(); r != roots.rend(); ++r) {
    if (*r < 0 || *r >= count) {
      throw WireframeError(file + ": scenes: node " + std::to_string(*r) + " out of range");
    }
    stack.push_back({*r, Mat4::Identity()});
  }
  while (!stack.empty()) {
    const Pending at = stack.back();
    stack.pop_back();
    const std::string where = file + ": nodes[" + std::to_string(at.index) + "]: ";
    if (reached[at.index]) {
      throw WireframeError(where +
                           "is reached twice (a cycle in children, or a node with two "
                           "parents)");
    }
    reached[at.index] = 1;
    const auto& node = model.nodes[at.index];
    const Mat4 toWorld = at.parent * localTransform(node, where);
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model.meshes.size())) {
        throw WireframeError(where + "mesh " + std::to_string(node.mesh) + " out of range (" +
                             std::to_string(model.meshes.size()) + " meshes)");
      }
      const auto& mesh = model.meshes[node.mesh];
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        collectPrimitive(model, mesh.primitives[p], toWorld,
                         file + ": meshes[" + std::to_string(node.mesh) + "].primitives[" +
                             std::to_string(p) + "]: ",
                         out);
      }
    }
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) {
      if (*c < 0 || *c >= count) {
        throw WireframeError(where + "child " + std::to_string(*c) + " out of range");
      }
      stack.push_back({*c, toWorld});
    }
  }
}

// ---------------------------------------------------------------------------------------
// Projection helpers.

// Liang-Barsky: narrows [t0, t1] to where f0 + t (f1 - f0) <= 0. False when empty.
bool clipHalfSpace(double f0, double f1, double& t0, double& t1) {
  if (f0 > 0 && f1 > 0) return false;
  if (f0 <= 0 && f1 <= 0) return true;
  const double t = f0 / (f0 - f1);
  if (f0 > 0) {
    t0 = std::max(t0, t);
  } else {
    t1 = std::min(t1, t);
  }
  return t0 <= t1;
}

}  // namespace

Wireframe loadWireframe(const std::string& path, double featureAngleDeg) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw WireframeError(path + ": no such file");
  std::vector<unsigned char> bytes;
  try {
    const std::string text = readFileBounded(path, kMaxModelBytes);
    bytes.assign(text.begin(), text.end());
  } catch (const FileReadError& e) {
    throw WireframeError(e.what());
  }
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  const bool binary =
      ext == ".glb" || (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0);
  const fs::path folder = fs::weakly_canonical(fs::absolute(path).parent_path(), ec);
  if (ec) throw WireframeError(path + ": cannot resolve its folder: " + ec.message());
  checkUris(readJsonPart(bytes, binary, path), folder, path);

  ConfinedFs confined{folder};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(
      {&confinedFileExists, &confinedExpandPath, &confinedReadFile, &refuseWrite, &confined});
  loader.SetImageLoader(&skipImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const std::string baseDir = folder.string();
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                           static_cast<unsigned int>(bytes.size()), baseDir)
             : loader.LoadASCIIFromString(&model, &err, &warn,
                                          reinterpret_cast<const char*>(bytes.data()),
                                          static_cast<unsigned int>(bytes.size()), baseDir);
  if (!ok) {
    while (!err.empty() && err.back() == '\n') err.pop_back();
    throw WireframeError(path + ": not a valid glTF 2.0 file: " + err);
  }

  std::vector<int> roots;
  if (model.defaultScene >= static_cast<int>(model.scenes.size())) {
    throw WireframeError(path + ": scene " + std::to_string(model.defaultScene) +
                         " out of range (" + std::to_string(model.scenes.size()) + " scenes)");
  }
  if (!model.scenes.empty()) {
    roots = model.scenes[std::max(0, model.defaultScene)].nodes;
  } else {
    std::vector<char> isChild(model.nodes.size(), 0);
    for (const auto& node : model.nodes) {
      for (int c : node.children) {
        if (c >= 0 && c < static_cast<int>(isChild.size())) isChild[c] = 1;
      }
    }
    for (size_t i = 0; i < model.nodes.size(); ++i) {
      if (!isChild[i]) roots.push_back(static_cast<int>(i));
    }
  }
  Collected collected;
  collectNodes(model, roots, path, collected);
  Wireframe wireframe;
  for (const auto& mesh : model.meshes) {
    if (!mesh.name.empty()) {
      wireframe.name = mesh.name;
      break;
    }
  }
  if (wireframe.name.empty()) wireframe.name = fs::path(path).stem().string();
  wireframe.segments = std::move(collected.lines);
  if (!collected.triangles.empty()) {
    const auto edges =
        featureEdges(collected.triangleVertices, collected.triangles, featureAngleDeg);
    wireframe.segments.insert(wireframe.segments.end(), edges.begin(), edges.end());
  }
  return wireframe;
}

std::vector<WireframeSegment> featureEdges(const std::vector<Vec3>& verticesW,
                                           const std::vector<std::array<int, 3>>& triangles,
                                           double featureAngleDeg) {
  // Weld vertices by position, so that flat-shaded seams (the same corner once per face)
  // join their faces. Tolerance: a millionth of the model's size.
  Eigen::AlignedBox3d box;
  for (const Vec3& v : verticesW) box.extend(v);
  const double weldTol = verticesW.empty() ? 1e-9 : std::max(1e-9, 1e-6 * box.diagonal().norm());
  struct CellHash {
    size_t operator()(const Eigen::Vector3i& c) const {
      return (static_cast<size_t>(c.x()) * 73856093u) ^ (static_cast<size_t>(c.y()) * 19349663u) ^
             (static_cast<size_t>(c.z()) * 83492791u);
    }
  };
  struct CellEq {
    bool operator()(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const { return a == b; }
  };
  std::unordered_map<Eigen::Vector3i, std::vector<int>, CellHash, CellEq> cells;
  std::vector<Vec3> welded;
  std::vector<int> weldOf(verticesW.size(), -1);
  auto cellOf = [&](const Vec3& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor((p.x() - box.min().x()) / weldTol)),
                           static_cast<int>(std::floor((p.y() - box.min().y()) / weldTol)),
                           static_cast<int>(std::floor((p.z() - box.min().z()) / weldTol)));
  };
  const bool gridUsable = box.isEmpty() || (box.diagonal() / weldTol).maxCoeff() < 1e9;
  for (size_t i = 0; i < verticesW.size(); ++i) {
    const Vec3& p = verticesW[i];
    if (!gridUsable) {
      weldOf[i] = static_cast<int>(welded.size());
      welded.push_back(p);
      continue;
    }
    const Eigen::Vector3i c = cellOf(p);
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx) {
      for (int dy = -1; dy <= 1 && found < 0; ++dy) {
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = cells.find(c + Eigen::Vector3i(dx, dy, dz));
          if (it == cells.end()) continue;
          for (int w : it->second) {
            if ((welded[w] - p).norm() <= weldTol) {
              found = w;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = static_cast<int>(welded.size());
      welded.push_back(p);
      cells[c].push_back(found);
    }
    weldOf[i] = found;
  }

  // Faces per welded edge.
  struct EdgeFaces {
    int count = 0;
    Vec3 n0 = Vec3::Zero(), n1 = Vec3::Zero();
  };
  std::unordered_map<uint64_t, EdgeFaces> edges;
  std::vector<uint64_t> edgeOrder;  // first-seen order, for a deterministic output
  auto key = [](int a, int b) {
    return (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
  };
  for (const auto& tri : triangles) {
    int w[3];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= static_cast<int>(verticesW.size())) {
        throw std::out_of_range("featureEdges: vertex index " + std::to_string(tri[k]) +
                                " out of range");
      }
      w[k] = weldOf[tri[k]];
    }
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;
    const Vec3 n = (welded[w[1]] - welded[w[0]]).cross(welded[w[2]] - welded[w[0]]);
    if (n.norm() <= 1e-12 * box.diagonal().squaredNorm()) continue;  // degenerate
    for (int k = 0; k < 3; ++k) {
      const uint64_t id = key(w[k], w[(k + 1) % 3]);
      auto [it, inserted] = edges.try_emplace(id);
      if (inserted) edgeOrder.push_back(id);
      EdgeFaces& e = it->second;
      (e.count == 0 ? e.n0 : e.n1) = n.normalized();
      ++e.count;
    }
  }
  const double cosFeature = std::cos(degToRad(featureAngleDeg));
  std::vector<std::pair<int, int>> feature;
  for (uint64_t id : edgeOrder) {
    const EdgeFaces& e = edges[id];
    if (e.count == 2 && e.n0.dot(e.n1) >= cosFeature) continue;
    feature.emplace_back(static_cast<int>(id >> 32), static_cast<int>(id & 0xffffffffu));
  }

  // Join collinear runs (a subdivided side is one segment).
  std::vector<std::vector<int>> at(welded.size());
  for (size_t i = 0; i < feature.size(); ++i) {
    at[feature[i].first].push_back(static_cast<int>(i));
    at[feature[i].second].push_back(static_cast<int>(i));
  }
  auto other = [&](int edge, int v) {
    return feature[edge].first == v ? feature[edge].second : feature[edge].first;
  };
  auto passThrough = [&](int v) {
    if (at[v].size() != 2) return false;
    const Vec3 a = (welded[other(at[v][0], v)] - welded[v]).normalized();
    const Vec3 b = (welded[other(at[v][1], v)] - welded[v]).normalized();
    return a.dot(b) < -1.0 + 1e-10;
  };
  std::vector<char> used(feature.size(), 0);
  std::vector<WireframeSegment> out;
  for (size_t i = 0; i < feature.size(); ++i) {
    if (used[i]) continue;
    used[i] = 1;
    int ends[2] = {feature[i].first, feature[i].second};
    for (int side = 0; side < 2; ++side) {
      int prevEdge = static_cast<int>(i);
      int v = ends[side];
      while (passThrough(v)) {
        const int next = at[v][0] == prevEdge ? at[v][1] : at[v][0];
        if (used[next]) break;
        used[next] = 1;
        v = other(next, v);
        prevEdge = next;
      }
      ends[side] = v;
    }
    out.push_back({welded[ends[0]], welded[ends[1]]});
  }
  return out;
}

void saveWireframeGltf(const Wireframe& wireframe, const std::string& path) {
  using nlohmann::json;
  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "Vantage"}};
  doc["scene"] = 0;
  doc["scenes"] = json::array({json{{"nodes", json::array({0})}}});
  json node = {{"name", wireframe.name}};
  if (!wireframe.segments.empty()) {
    std::vector<float> xyz;
    xyz.reserve(wireframe.segments.size() * 6);
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& s : wireframe.segments) {
      for (const Vec3* p : {&s.aW, &s.bW}) {
        if (!p->allFinite()) {
          throw WireframeError(path + ": cannot save a segment with a non-finite end");
        }
        for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>((*p)[k]));
      }
    }
    for (size_t i = 0; i < xyz.size(); ++i) {
      lo[i % 3] = std::min<double>(lo[i % 3], xyz[i]);
      hi[i % 3] = std::max<double>(hi[i % 3], xyz[i]);
    }
    const size_t byteLength = xyz.size() * sizeof(float);
    node["mesh"] = 0;
    doc["meshes"] = json::array({json{
        {"name", wireframe.name},
        {"primitives",
         json::array({json{{"attributes", {{"POSITION", 0}}}, {"mode", TINYGLTF_MODE_LINE}}})}}});
    doc["accessors"] = json::array({json{{"bufferView", 0},
                                         {"componentType", TINYGLTF_COMPONENT_TYPE_FLOAT},
                                         {"count", xyz.size() / 3},
                                         {"type", "VEC3"},
                                         {"min", {lo.x(), lo.y(), lo.z()}},
                                         {"max", {hi.x(), hi.y(), hi.z()}}}});
    doc["bufferViews"] = json::array(
        {json{{"buffer", 0}, {"byteLength", byteLength}, {"target", 34962}}});  // ARRAY_BUFFER
    doc["buffers"] = json::array({json{
        {"byteLength", byteLength},
        {"uri", "data:application/octet-stream;base64," + base64Encode(xyz.data(), byteLength)}}});
  }
  doc["nodes"] = json::array({node});
  writeFileAtomic(path, doc.dump(1) + "\n");
}

std::vector<Polyline2> projectWireframe(const Wireframe& wireframe, const PinholeCamera& camera,
                                        const Mat3& R_VW, const Vec3& viewpointW, double maxStepPx,
                                        double marginPx) {
  const double lo = -0.5 - marginPx;
  const double hiU = camera.width() - 0.5 + marginPx;
  const double hiV = camera.height() - 0.5 + marginPx;
  // The normalised-coordinate box that holds image + margin (undistorted), widened so that
  // the pixel cut below, not this one, decides.
  double xMin = 1e300, xMax = -1e300, yMin = 1e300, yMax = -1e300;
  constexpr int kBorderSamples = 32;
  for (int i = 0; i <= kBorderSamples; ++i) {
    const double f = static_cast<double>(i) / kBorderSamples;
    for (const Vec2& px : {Vec2(lo + f * (hiU - lo), lo), Vec2(lo + f * (hiU - lo), hiV),
                           Vec2(lo, lo + f * (hiV - lo)), Vec2(hiU, lo + f * (hiV - lo))}) {
      const Vec2 xy = camera.pixelToNormalized(px);
      xMin = std::min(xMin, xy.x());
      xMax = std::max(xMax, xy.x());
      yMin = std::min(yMin, xy.y());
      yMax = std::max(yMax, xy.y());
    }
  }
  const double padX = 0.1 * (xMax - xMin), padY = 0.1 * (yMax - yMin);
  xMin -= padX, xMax += padX, yMin -= padY, yMax += padY;
  maxStepPx = std::max(maxStepPx, 0.5);

  auto inBox = [&](const Vec2& p) {
    return p.x() >= lo && p.x() <= hiU && p.y() >= lo && p.y() <= hiV;
  };
  std::vector<Polyline2> out;
  for (size_t segment = 0; segment < wireframe.segments.size(); ++segment) {
    const WireframeSegment& seg = wireframe.segments[segment];
    const Vec3 a = R_VW * (seg.aW - viewpointW);
    const Vec3 b = R_VW * (seg.bW - viewpointW);
    if (!a.allFinite() || !b.allFinite()) continue;
    const double nearZ = 1e-9 * std::max({a.norm(), b.norm(), 1e-300});
    double t0 = 0, t1 = 1;
    // In front (Z <= -nearZ), then inside the box: x = X / -Z, y = Y / Z (y down).
    const bool visible = clipHalfSpace(a.z() + nearZ, b.z() + nearZ, t0, t1) &&
                         clipHalfSpace(a.x() + xMax * a.z(), b.x() + xMax * b.z(), t0, t1) &&
                         clipHalfSpace(-a.x() - xMin * a.z(), -b.x() - xMin * b.z(), t0, t1) &&
                         clipHalfSpace(-a.y() + yMax * a.z(), -b.y() + yMax * b.z(), t0, t1) &&
                         clipHalfSpace(a.y() - yMin * a.z(), b.y() - yMin * b.z(), t0, t1);
    if (!visible) continue;
    auto pixelAt = [&](double t) {
      const Vec3 p = a + t * (b - a);
      return camera.normalizedToPixel(Vec2(p.x() / -p.z(), p.y() / p.z()));
    };
    // Adaptive subdivision in the segment parameter: perspective makes equal steps in t
    // unequal on screen.
    std::vector<std::pair<double, Vec2>> samples = {{t0, pixelAt(t0)}};
    std::function<void(double, const Vec2&, double, const Vec2&, int)> refine =
        [&](double ta, const Vec2& pa, double tb, const Vec2& pb, int depth) {
          if (depth < 24 && (pb - pa).norm() > maxStepPx) {
            const double tm = 0.5 * (ta + tb);
            const Vec2 pm = pixelAt(tm);
            refine(ta, pa, tm, pm, depth + 1);
            refine(tm, pm, tb, pb, depth + 1);
            return;
          }
          samples.emplace_back(tb, pb);
        };
    refine(t0, samples.front().second, t1, pixelAt(t1), 0);

    // Cut the polyline to image + margin.
    Polyline2 current;
    current.segmentIndex = static_cast<int>(segment);
    auto flush = [&] {
      if (current.pointsPx.size() >= 2) out.push_back(std::move(current));
      current = Polyline2{};
      current.segmentIndex = static_cast<int>(segment);
    };
    for (size_t i = 0; i + 1 < samples.size(); ++i) {
      const Vec2 p = samples[i].second, q = samples[i + 1].second;
      double s0 = 0, s1 = 1;
      const bool keep = clipHalfSpace(lo - p.x(), lo - q.x(), s0, s1) &&
                        clipHalfSpace(p.x() - hiU, q.x() - hiU, s0, s1) &&
                        clipHalfSpace(lo - p.y(), lo - q.y(), s0, s1) &&
                        clipHalfSpace(p.y() - hiV, q.y() - hiV, s0, s1);
      if (!keep) {
        flush();
        continue;
      }
      const Vec2 from = p + s0 * (q - p), to = p + s1 * (q - p);
      if (current.pointsPx.empty() || (current.pointsPx.back() - from).norm() > 1e-9) {
        flush();
        current.pointsPx.push_back(from);
      }
      current.pointsPx.push_back(to);
      if (s1 < 1.0 && !inBox(q)) flush();
    }
    flush();
  }
  return out;
}

}  // namespace vantage
