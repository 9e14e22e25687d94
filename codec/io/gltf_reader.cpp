// glTF 2.0 reader (JSON .gltf and binary .glb), parsed by tinygltf. Takes the TRIANGLES
// primitives of every mesh the scene draws, with the nodes' transforms applied; with no
// scene at all, every mesh once, untransformed. Accessors are bounds-checked here, since
// the parser does not check them against their buffers.

// tinygltf comes prebuilt; these only drop the header's default image and file
// callbacks, which are replaced below.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_FS
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/byte_io.h"
#include "io/formats.h"
#include "io/mesh_builder.h"

namespace patchwave::io {
namespace {

// File access for external buffers: only below baseDir, and none when baseDir is empty.
struct FileAccess {
  std::string baseDir;
  std::string refused;  // the first external file that was not allowed
};

bool isImagePath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  for (const char* e : {".png", ".jpg", ".jpeg", ".ktx2", ".webp", ".PNG", ".JPG", ".JPEG"})
    if (ext == e) return true;
  return false;
}

bool fileExists(const std::string& path, void* user) {
  auto* access = static_cast<FileAccess*>(user);
  // Textures are never decoded, so there is no point in reading them.
  if (isImagePath(path)) return false;
  if (access->baseDir.empty() || path.rfind(access->baseDir, 0) != 0) {
    if (access->refused.empty()) access->refused = path;
    return false;
  }
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

std::string expandFilePath(const std::string& path, void*) { return path; }

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  if (!fileExists(path, user)) {
    if (err) *err += "not allowed to read " + path;
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    if (err) *err += "cannot read " + path;
    return false;
  }
  return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not supported";
  return false;
}

bool ignoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// The GLB container is checked here, so that its errors carry byte offsets; tinygltf
// then sees exactly the `length` bytes the header declares.
Status checkGlb(std::string_view b, const std::string& name, size_t& length) {
  auto error = [&](size_t at, std::string_view message) { return locatedError(name, "byte", at, message); };
  if (b.size() < 20) return error(b.size(), "truncated GLB header");
  const uint32_t version = loadScalar<uint32_t>(b.data() + 4, Endian::kLittle);
  const uint32_t declared = loadScalar<uint32_t>(b.data() + 8, Endian::kLittle);
  const uint32_t jsonLength = loadScalar<uint32_t>(b.data() + 12, Endian::kLittle);
  const uint32_t jsonType = loadScalar<uint32_t>(b.data() + 16, Endian::kLittle);
  if (version != 2) return error(4, "GLB version " + std::to_string(version) + " is not supported (2 expected)");
  if (declared > b.size())
    return error(
        8, "the header declares " + std::to_string(declared) + " bytes but the file has " + std::to_string(b.size()));
  if (jsonType != 0x4E4F534Au) return error(16, "the first GLB chunk is not JSON");
  const uint64_t jsonEnd = 20 + uint64_t(jsonLength);
  if (jsonLength == 0 || jsonEnd > declared)
    return error(12, "JSON chunk of " + std::to_string(jsonLength) + " bytes does not fit in the file");
  if (jsonEnd + 8 <= declared) {
    const uint32_t binLength = loadScalar<uint32_t>(b.data() + jsonEnd, Endian::kLittle);
    if (jsonEnd + 8 + binLength > declared)
      return error(size_t(jsonEnd), "binary chunk of " + std::to_string(binLength) + " bytes does not fit in the file");
  }
  length = declared;
  return Status::Ok();
}

// Where an accessor's elements are, after checking that they all lie inside its buffer.
struct Elements {
  const unsigned char* data = nullptr;
  size_t stride = 0;
  size_t count = 0;
};

size_t componentSize(int componentType) {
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

class SceneCollector {
 public:
  SceneCollector(const tinygltf::Model& model, const std::string& name) : model_(model), name_(name) {}

  Status collect() {
    const int scene = model_.defaultScene >= 0 ? model_.defaultScene : (model_.scenes.empty() ? -1 : 0);
    if (scene < 0) {
      for (size_t m = 0; m < model_.meshes.size(); ++m)
        PW_RETURN_IF_ERROR(addMesh(int(m), Eigen::Affine3d::Identity()));
    } else {
      if (size_t(scene) >= model_.scenes.size()) return error("scene " + std::to_string(scene) + " does not exist");
      visited_.assign(model_.nodes.size(), false);
      for (int n : model_.scenes[size_t(scene)].nodes) PW_RETURN_IF_ERROR(visit(n, Eigen::Affine3d::Identity()));
    }
    return checkHasFaces(name_, mesh_, faces_);
  }

  TriMesh& mesh() { return mesh_; }

 private:
  Status error(const std::string& message) const { return fileError(name_, message); }

  Status visit(int n, const Eigen::Affine3d& parent) {
    if (n < 0 || size_t(n) >= model_.nodes.size()) return error("node " + std::to_string(n) + " does not exist");
    // A node has at most one parent, which also rules out cycles.
    if (visited_[size_t(n)]) return error("node " + std::to_string(n) + " is reached twice (a cycle, or two parents)");
    visited_[size_t(n)] = true;
    const tinygltf::Node& node = model_.nodes[size_t(n)];
    Eigen::Affine3d local;
    PW_RETURN_IF_ERROR(localTransform(node, n, local));
    const Eigen::Affine3d world = parent * local;
    if (node.mesh >= 0) PW_RETURN_IF_ERROR(addMesh(node.mesh, world));
    for (int child : node.children) PW_RETURN_IF_ERROR(visit(child, world));
    return Status::Ok();
  }

  Status localTransform(const tinygltf::Node& node, int n, Eigen::Affine3d& out) const {
    const std::string where = "node " + std::to_string(n);
    for (const auto* v : {&node.matrix, &node.translation, &node.rotation, &node.scale})
      for (double x : *v)
        if (!std::isfinite(x)) return error(where + " has a non-finite transform");
    out = Eigen::Affine3d::Identity();
    if (node.matrix.size() == 16) {
      out.matrix() = Eigen::Map<const Eigen::Matrix4d>(node.matrix.data());  // column-major, as glTF
      return Status::Ok();
    }
    if (!node.matrix.empty()) return error(where + ": 'matrix' needs 16 numbers");
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) return error(where + ": 'translation' needs 3 numbers");
      out.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) return error(where + ": 'rotation' needs 4 numbers");
      Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      if (q.norm() > 0) out.rotate(q.normalized());
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) return error(where + ": 'scale' needs 3 numbers");
      out.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
    }
    return Status::Ok();
  }

  Status elements(int index, int type, const std::string& what, Elements& out) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      return error(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    const std::string where = what + ": accessor " + std::to_string(index);
    if (a.sparse.isSparse) return Unsupported(name_ + ": " + where + " is sparse, which is not supported");
    if (a.type != type) return error(where + " has the wrong type");
    const size_t elementSize = componentSize(a.componentType) * size_t(type == TINYGLTF_TYPE_VEC3 ? 3 : 1);
    if (elementSize == 0) return error(where + " has an unknown component type");
    out = Elements{};
    if (a.count == 0) return Status::Ok();
    if (a.bufferView < 0 || size_t(a.bufferView) >= model_.bufferViews.size())
      return error(where + " has no buffer view");
    const tinygltf::BufferView& view = model_.bufferViews[size_t(a.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= model_.buffers.size())
      return error(where + ": its buffer view refers to a missing buffer");
    const std::vector<unsigned char>& buffer = model_.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset)
      return error(where + ": buffer view " + std::to_string(a.bufferView) + " extends past its buffer");
    const size_t stride = view.byteStride ? view.byteStride : elementSize;
    if (stride < elementSize) return error(where + ": byte stride smaller than an element");
    // The last element must end inside the view; (count - 1) * stride is compared by
    // division so that it cannot overflow.
    if (a.byteOffset > view.byteLength || elementSize > view.byteLength - a.byteOffset ||
        a.count - 1 > (view.byteLength - a.byteOffset - elementSize) / stride)
      return error(where + ": " + std::to_string(a.count) + " elements do not fit in buffer view " +
                   std::to_string(a.bufferView));
    out.data = buffer.data() + view.byteOffset + a.byteOffset;
    out.stride = stride;
    out.count = a.count;
    return Status::Ok();
  }

  Status addMesh(int m, const Eigen::Affine3d& transform) {
    if (m < 0 || size_t(m) >= model_.meshes.size()) return error("mesh " + std::to_string(m) + " does not exist");
    const auto& primitives = model_.meshes[size_t(m)].primitives;
    for (size_t p = 0; p < primitives.size(); ++p)
      PW_RETURN_IF_ERROR(
          addPrimitive(primitives[p], "mesh " + std::to_string(m) + " primitive " + std::to_string(p), transform));
    return Status::Ok();
  }

  Status addPrimitive(const tinygltf::Primitive& prim, const std::string& what, const Eigen::Affine3d& transform) {
    if (prim.mode >= 0 && prim.mode != TINYGLTF_MODE_TRIANGLES) return Status::Ok();  // points, lines, strips
    const auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end()) return error(what + " has no POSITION");
    const int accessor = position->second;
    Elements pos;
    PW_RETURN_IF_ERROR(elements(accessor, TINYGLTF_TYPE_VEC3, what + " POSITION", pos));
    if (model_.accessors[size_t(accessor)].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
      return Unsupported(name_ + ": " + what + ": POSITION components that are not float are not supported");
    const size_t base = mesh_.positions.size();
    if (pos.count > UINT32_MAX - base) return Unsupported(name_ + ": more than 2^32-1 vertices are not supported");
    mesh_.positions.reserve(base + pos.count);
    for (size_t i = 0; i < pos.count; ++i) {
      const char* p = reinterpret_cast<const char*>(pos.data + i * pos.stride);
      const Vec3 v(loadScalar<float>(p, Endian::kLittle), loadScalar<float>(p + 4, Endian::kLittle),
                   loadScalar<float>(p + 8, Endian::kLittle));
      if (!isFinite(v)) return error(what + ": vertex " + ordinal(i, pos.count) + " has a non-finite coordinate");
      mesh_.positions.push_back(transform * v);
    }
    // A mirroring transform turns the faces inside out; swapping two corners undoes it.
    const bool flip = transform.linear().determinant() < 0;
    auto addTriangle = [&](uint64_t a, uint64_t b, uint64_t c) {
      uint32_t t[3] = {uint32_t(base + a), uint32_t(base + (flip ? c : b)), uint32_t(base + (flip ? b : c))};
      addPolygon(mesh_.triangles, t, 3);
      ++faces_;
    };

    if (prim.indices < 0) {
      if (pos.count % 3 != 0)
        return error(what + ": " + std::to_string(pos.count) + " vertices do not make whole triangles");
      for (size_t i = 0; i < pos.count; i += 3) addTriangle(i, i + 1, i + 2);
      return Status::Ok();
    }
    Elements idx;
    PW_RETURN_IF_ERROR(elements(prim.indices, TINYGLTF_TYPE_SCALAR, what + " indices", idx));
    const int type = model_.accessors[size_t(prim.indices)].componentType;
    if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      return error(what + ": indices must be unsigned integers");
    if (idx.count % 3 != 0)
      return error(what + ": " + std::to_string(idx.count) + " indices do not make whole triangles");
    uint64_t corner[3];
    for (size_t i = 0; i < idx.count; ++i) {
      const char* p = reinterpret_cast<const char*>(idx.data + i * idx.stride);
      const uint64_t v = type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? loadScalar<uint8_t>(p, Endian::kLittle)
                         : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? loadScalar<uint16_t>(p, Endian::kLittle)
                                                                          : loadScalar<uint32_t>(p, Endian::kLittle);
      if (v >= pos.count)
        return error(what + ": index " + std::to_string(v) + " out of range (" + std::to_string(pos.count) +
                     " vertices)");
      corner[i % 3] = v;
      if (i % 3 == 2) addTriangle(corner[0], corner[1], corner[2]);
    }
    return Status::Ok();
  }

  const tinygltf::Model& model_;
  const std::string& name_;
  TriMesh mesh_;
  uint64_t faces_ = 0;
  std::vector<bool> visited_;
};

std::string firstLine(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  return line.empty() ? "unknown error" : line;
}

}  // namespace

StatusOr<TriMesh> readGltf(std::string_view bytes, const std::string& name, const std::string& baseDir) {
  const bool binary = bytes.substr(0, 4) == "glTF";
  size_t length = bytes.size();
  if (binary) {
    PW_RETURN_IF_ERROR(checkGlb(bytes, name, length));
  } else if (bytes.size() > UINT32_MAX) {
    return Unsupported(name + ": glTF JSON of 4 GiB or more is not supported");
  }

  FileAccess access{baseDir, ""};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&ignoreImage, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fileExists, &expandFilePath, &readWholeFile, &writeWholeFile, &access});
  tinygltf::Model model;
  std::string err, warn;
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                           unsigned(length), baseDir)
             : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(length), baseDir);
  if (!ok) {
    if (!access.refused.empty() && baseDir.empty())
      return fileError(
          name, "refers to an external file (" + access.refused + "), which is not read for a mesh held in memory");
    return fileError(name, "invalid glTF: " + firstLine(err));
  }
  SceneCollector collector(model, name);
  PW_RETURN_IF_ERROR(collector.collect());
  return std::move(collector.mesh());
}

}  // namespace patchwave::io
