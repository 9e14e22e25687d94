// JavaScript bindings of the decoder side (embind). Failures are returned as messages,
// never thrown across the boundary: index.mjs turns them into JavaScript errors.
#include <emscripten/bind.h>
#include <emscripten/val.h>
#include <malloc.h>

#include <new>
#include <optional>
#include <string>
#include <vector>

#include "core/crc32.h"
#include "geometry.h"
#include "patchwave/decode.h"
#include "hierarchy/hierarchy.h"

namespace pw = patchwave;
using emscripten::val;

namespace {

// The decoder's size limit (decode.h) keeps a hierarchy inside 32-bit WebAssembly memory.
constexpr uint64_t kMaxFinestFaces = pw::kMaxDecodedFaces;

// Copies a JavaScript typed array into a vector with one memcpy.
template <class T>
void fromTypedArray(const val& array, std::vector<T>* out) {
  out->resize(array["length"].as<size_t>());
  val view(emscripten::typed_memory_view(out->size(), out->data()));
  view.call<void>("set", array);
}

template <class T>
std::vector<T> fromTypedArray(const val& array) {
  std::vector<T> out;
  fromTypedArray(array, &out);
  return out;
}

// Runs `body`, turning a failed allocation into a message (the module survives it).
template <class F>
std::string guarded(F&& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return "out of memory";
  }
}

val floatArray(const std::array<float, 3>& a) {
  val out = val::array();
  for (float x : a) out.call<void>("push", x);
  return out;
}

val doubleArray(const std::array<double, 3>& a) {
  val out = val::array();
  for (double x : a) out.call<void>("push", x);
  return out;
}

const char* chunkKindName(pw::ChunkKind kind) {
  switch (kind) {
    case pw::ChunkKind::kBase: return "base";
    case pw::ChunkKind::kPatchStream: return "patch";
    case pw::ChunkKind::kSeamStream: return "seam";
  }
  return "unknown";
}

// {size} or {error}: how many bytes header and index take, from the first 32.
val headerAndIndexSize(const val& bytes) {
  const std::vector<uint8_t> data = fromTypedArray<uint8_t>(bytes);
  auto size = pw::bundleHeaderAndIndexSize(data.data(), data.size());
  val out = val::object();
  if (size.ok()) out.set("size", double(*size));
  else out.set("error", size.status().message());
  return out;
}

// Bytes the allocator hands out now (tests check that dispose() returns them).
double heapInUse() { return double(mallinfo().uordblks); }

class BundleDecoderHandle {
 public:
  std::string open(const val& bytes) {
    return guarded([&]() -> std::string {
      fromTypedArray(bytes, &scratch_);
      auto opened = pw::BundleDecoder::open(scratch_.data(), scratch_.size());
      if (!opened.ok()) return opened.status().message();
      decoder_.emplace(std::move(opened).value());
      const pw::BundleIndex& index = decoder_->index();
      baseFacePatch_.assign(index.patchOfBaseFace.begin(), index.patchOfBaseFace.end());
      return "";
    });
  }

  // The index as a plain object (u64 fields as numbers: exact below 2^53).
  val index() const {
    if (!decoder_) return val::null();
    const pw::BundleIndex& x = decoder_->index();
    val out = val::object();
    out.set("versionMajor", x.versionMajor);
    out.set("versionMinor", x.versionMinor);
    out.set("flags", x.flags);
    out.set("fileSize", double(x.fileSize));
    out.set("inputVertices", x.inputVertices);
    out.set("inputFaces", x.inputFaces);
    out.set("baseVertices", x.baseVertices);
    out.set("baseFaces", x.baseFaces);
    out.set("levels", x.levels);
    val box = val::object();
    box.set("min", doubleArray(x.boxMin));
    box.set("max", doubleArray(x.boxMax));
    out.set("box", box);
    out.set("remeshRms", x.remeshRms);
    out.set("remeshHausdorff", x.remeshHausdorff);
    val chunks = val::array();
    for (const pw::ChunkRecord& c : x.chunks) {
      val chunk = val::object();
      chunk.set("kind", std::string(chunkKindName(c.kind)));
      chunk.set("crc32", c.crc32);
      chunk.set("offset", double(c.offset));
      chunk.set("length", double(c.length));
      chunks.call<void>("push", chunk);
    }
    out.set("chunks", chunks);
    val patches = val::array(), seams = val::array();
    for (uint32_t s = 0; s < x.streamCount(); ++s) {
      const pw::StreamRecord& p = x.stream(s);
      val patch = val::object();
      patch.set("stream", s);
      patch.set("kind", std::string(s < x.patches.size() ? "patch" : "seam"));
      patch.set("chunk", p.chunk);
      patch.set("offset", double(x.chunks[p.chunk].offset));
      patch.set("length", double(x.chunks[p.chunk].length));
      patch.set("crc32", x.chunks[p.chunk].crc32);
      patch.set("cluster", p.cluster);
      patch.set("filter", p.filter);
      patch.set("normalShift", p.normalShift);
      patch.set("flags", p.flags);
      patch.set("complete", (p.flags & pw::kStreamComplete) != 0);
      patch.set("step", p.step);
      val pbox = val::object();
      pbox.set("min", floatArray(p.boxMin));
      pbox.set("max", floatArray(p.boxMax));
      patch.set("box", pbox);
      val cone = val::object();
      cone.set("axis", floatArray(p.coneAxis));
      cone.set("cos", p.coneCos);
      patch.set("cone", cone);
      val truncation = val::array();
      for (const pw::TruncationRecord& t : p.truncation) {
        val point = val::object();
        point.set("bytes", t.bytes);
        point.set("rmsError", t.rmsError);
        truncation.call<void>("push", point);
      }
      patch.set("truncation", truncation);
      if (s < x.patches.size()) {
        patches.call<void>("push", patch);
      } else {
        val two = val::array();
        two.call<void>("push", p.patches[0]);
        two.call<void>("push", p.patches[1]);
        patch.set("patches", two);
        seams.call<void>("push", patch);
      }
    }
    out.set("seams", seams);
    val order = val::array();
    for (const pw::FetchStep& f : x.fetchOrder) {
      val step = val::object();
      step.set("stream", f.stream);
      step.set("bytes", f.bytes);
      order.call<void>("push", step);
    }
    out.set("fetchOrder", order);
    val partition = val::global("Uint32Array").new_(x.patchOfBaseFace.size());
    partition.call<void>("set", val(emscripten::typed_memory_view(x.patchOfBaseFace.size(), x.patchOfBaseFace.data())));
    out.set("patchOfBaseFace", partition);
    out.set("extensionTags", [&] {
      val tags = val::array();
      for (const pw::ExtensionSection& e : x.extensions) tags.call<void>("push", e.tag);
      return tags;
    }());
    out.set("patches", patches);
    return out;
  }

  // {offset, length} of the Draco bitstream inside the base chunk, or {error}. Checks
  // the chunk's length and CRC against the index first.
  val checkBaseChunk(const val& bytes) {
    val out = val::object();
    std::string error = guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      fromTypedArray(bytes, &scratch_);
      const pw::ChunkRecord& chunk = decoder_->index().chunks[0];
      if (scratch_.size() != chunk.length)
        return "base chunk: " + std::to_string(scratch_.size()) + " bytes, the index says " +
               std::to_string(chunk.length);
      if (pw::crc32(scratch_.data(), scratch_.size()) != chunk.crc32) return "base chunk: CRC mismatch";
      auto draco = pw::baseChunkDraco(scratch_.data(), scratch_.size());
      if (!draco.ok()) return draco.status().message();
      out.set("offset", double(draco->data - scratch_.data()));
      out.set("length", double(draco->size));
      return "";
    });
    if (!error.empty()) out.set("error", error);
    return out;
  }

  // The base mesh as Draco decoded it: float32 x, y, z per vertex, 3 indices per face.
  std::string setBaseMesh(const val& positions, const val& faces) {
    return guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      const std::vector<float> p = fromTypedArray<float>(positions);
      const std::vector<uint32_t> f = fromTypedArray<uint32_t>(faces);
      if (p.size() % 3 != 0 || f.size() % 3 != 0)
        return "base mesh: array lengths " + std::to_string(p.size()) + " and " + std::to_string(f.size()) +
               " are not multiples of 3";
      pw::TriMesh base;
      base.positions.resize(p.size() / 3);
      for (size_t v = 0; v < base.positions.size(); ++v)  // float to double, as native decoding does
        base.positions[v] = pw::Vec3(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
      base.triangles.resize(f.size() / 3);
      for (size_t t = 0; t < base.triangles.size(); ++t) base.triangles[t] = {f[3 * t], f[3 * t + 1], f[3 * t + 2]};
      const pw::Status status = decoder_->setBaseMesh(base);
      if (!status.ok()) return status.message();
      std::vector<uint8_t>().swap(finished_);
      finished_.assign(decoder_->index().streamCount(), 0);
      clearGeometry();
      return "";
    });
  }

  bool hasBase() const { return decoder_ && decoder_->hasBase(); }

  // The streams patch `patch` needs (its own, then its seams'), as an array.
  val streamsOfPatch(uint32_t patch) const {
    val out = val::array();
    if (!hasBase()) return out;
    for (const uint32_t s : decoder_->streamsOfPatch(patch)) out.call<void>("push", s);
    return out;
  }

  std::string feedPatch(uint32_t patch, const val& bytes) {
    return guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      fromTypedArray(bytes, &scratch_);
      const pw::Status status = decoder_->feedStream(patch, scratch_.data(), scratch_.size());
      return status.ok() ? "" : status.message();
    });
  }

  std::string finishPatch(uint32_t patch) {
    return guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      const pw::Status status = decoder_->finishStream(patch);
      if (!status.ok()) return status.message();
      finished_[patch] = 1;
      return "";
    });
  }

  std::string dropPatch(uint32_t patch) {
    return guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      const pw::Status status = decoder_->dropStream(patch);
      if (!status.ok()) return status.message();
      finished_[patch] = 0;
      return "";
    });
  }

  // Synthesises the surface with a depth per patch (Int32Array; -1 or missing: the
  // finest), stitched where neighbours differ, and fills the output arrays.
  std::string decodePatches(const val& depths, int depth) {
    return guarded([&]() -> std::string {
      if (!hasBase()) return "no base mesh yet";
      pw::MeshRequest request;
      request.patchDepth = fromTypedArray<int>(depths);
      request.depth = depth;
      clearGeometry();
      auto decoded = decoder_->mesh(request);
      if (!decoded.ok()) return decoded.status().message();
      mesh_ = std::move(decoded->mesh);
      depth_ = -1;
      pw::floatPositions(mesh_.positions, &positions_);
      pw::areaWeightedNormals(mesh_.positions, mesh_.triangles, &normals_);
      patchIds_.assign(mesh_.positions.size(), 0);
      std::vector<uint8_t> seen(mesh_.positions.size(), 0);
      for (size_t f = 0; f < mesh_.triangles.size(); ++f)
        for (const uint32_t v : mesh_.triangles[f])
          if (!seen[v]) {
            seen[v] = 1;
            patchIds_[v] = uint16_t(decoded->facePatch[f]);
          }
      return "";
    });
  }
  uint32_t meshVertexCount() const { return uint32_t(mesh_.positions.size()); }
  uint32_t meshFaceCount() const { return uint32_t(mesh_.triangles.size()); }

  double bytesReceived(uint32_t patch) const {
    if (!hasBase() || patch >= finished_.size()) return 0;
    return double(decoder_->bytesReceived(patch));
  }
  bool patchFinished(uint32_t patch) const { return patch < finished_.size() && finished_[patch]; }

  // Vertex and face counts of a level (0 before the base mesh, or for a level out of range).
  uint32_t vertexCount(int level) const {
    return hasBase() && level >= 0 && level <= decoder_->hierarchy().levels() ? decoder_->hierarchy().vertexCount(level) : 0;
  }
  uint32_t faceCount(int level) const {
    return hasBase() && level >= 0 && level <= decoder_->hierarchy().levels() ? decoder_->hierarchy().faceCount(level) : 0;
  }

  // Synthesises the surface at `depth` (-1: the finest) and fills the output arrays.
  std::string decode(int depth) {
    return guarded([&]() -> std::string {
      if (!hasBase()) return "no base mesh yet";
      const int levels = decoder_->hierarchy().levels();
      if (depth < -1 || depth > levels)
        return "depth " + std::to_string(depth) + " out of range (0.." + std::to_string(levels) + ", or -1)";
      if (depth < 0) depth = levels;
      clearGeometry();
      auto decoded = decoder_->mesh(depth);
      if (!decoded.ok()) return decoded.status().message();
      mesh_ = std::move(decoded).value();
      depth_ = depth;
      pw::floatPositions(mesh_.positions, &positions_);
      pw::areaWeightedNormals(mesh_.positions, mesh_.triangles, &normals_);
      pw::vertexPatchIds(mesh_.triangles, depth, baseFacePatch_, uint32_t(mesh_.positions.size()), &patchIds_);
      return "";
    });
  }

  // Views on module memory of the last decode(): valid until the next call that may grow it.
  int depth() const { return depth_; }
  val positions() const { return val(emscripten::typed_memory_view(positions_.size(), positions_.data())); }
  val positions64() const {
    return val(emscripten::typed_memory_view(mesh_.positions.size() * 3,
                                             reinterpret_cast<const double*>(mesh_.positions.data())));
  }
  val normals() const { return val(emscripten::typed_memory_view(normals_.size(), normals_.data())); }
  val indices() const {
    return val(emscripten::typed_memory_view(mesh_.triangles.size() * 3,
                                             reinterpret_cast<const uint32_t*>(mesh_.triangles.data())));
  }
  val patchIds() const { return val(emscripten::typed_memory_view(patchIds_.size(), patchIds_.data())); }

 private:
  void clearGeometry() {
    mesh_ = pw::TriMesh{};
    depth_ = -1;
    std::vector<float>().swap(positions_);
    std::vector<float>().swap(normals_);
    std::vector<uint16_t>().swap(patchIds_);
  }

  std::optional<pw::BundleDecoder> decoder_;
  std::vector<uint8_t> scratch_;  // input bytes, reused so that feeding does not churn the heap
  std::vector<uint16_t> baseFacePatch_;  // patch ids beyond 65535 wrap in patchIds()
  std::vector<uint8_t> finished_;
  pw::TriMesh mesh_;
  int depth_ = -1;
  std::vector<float> positions_, normals_;
  std::vector<uint16_t> patchIds_;
};

class HierarchyHandle {
 public:
  HierarchyHandle(uint32_t baseVertexCount, const val& faces, int levels) {
    error_ = guarded([&]() -> std::string {
      const std::vector<uint32_t> flat = fromTypedArray<uint32_t>(faces);
      if (flat.size() % 3 != 0)
        return "face index array length " + std::to_string(flat.size()) + " is not a multiple of 3";
      if (levels >= 0 && levels <= pw::kMaxLevels && (uint64_t(flat.size() / 3) << (2 * levels)) > kMaxFinestFaces)
        return pw::tooManyDecodedFaces(uint64_t(flat.size() / 3) << (2 * levels), levels);
      std::vector<pw::Triangle> triangles(flat.size() / 3);
      for (size_t i = 0; i < triangles.size(); ++i)
        triangles[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
      auto built = pw::Hierarchy::build(baseVertexCount, triangles, levels);
      if (!built.ok()) return built.status().message();
      hierarchy_ = std::move(built).value();
      return "";
    });
  }

  std::string error() const { return error_; }
  int levels() const { return hierarchy_.levels(); }
  uint32_t vertexCount(int j) const { return valid(j) ? hierarchy_.vertexCount(j) : 0; }
  uint32_t faceCount(int j) const { return valid(j) ? hierarchy_.faceCount(j) : 0; }
  uint32_t edgeCount(int j) const { return valid(j) ? hierarchy_.edgeCount(j) : 0; }
  // A view on module memory: valid until the next call that may grow memory.
  val faces(int j) const {
    if (!valid(j)) return val::null();
    const auto& f = hierarchy_.faces(j);
    return val(emscripten::typed_memory_view(f.size() * 3, reinterpret_cast<const uint32_t*>(f.data())));
  }
  val edges(int j) const {
    if (!valid(j)) return val::null();
    std::vector<uint32_t> flat;
    flat.reserve(size_t(hierarchy_.edgeCount(j)) * 2);
    for (uint32_t e = 0; e < hierarchy_.edgeCount(j); ++e) {
      flat.push_back(hierarchy_.edge(j, e).vertex[0]);
      flat.push_back(hierarchy_.edge(j, e).vertex[1]);
    }
    val out = val::global("Uint32Array").new_(flat.size());
    out.call<void>("set", val(emscripten::typed_memory_view(flat.size(), flat.data())));
    return out;
  }

 private:
  bool valid(int j) const { return error_.empty() && j >= 0 && j <= hierarchy_.levels(); }

  pw::Hierarchy hierarchy_ = {};
  std::string error_;
};

}  // namespace

EMSCRIPTEN_BINDINGS(patchwave) {
  emscripten::function("headerAndIndexSize", &headerAndIndexSize);
  emscripten::function("heapInUse", &heapInUse);

  emscripten::class_<BundleDecoderHandle>("BundleDecoder")
      .constructor<>()
      .function("open", &BundleDecoderHandle::open)
      .function("index", &BundleDecoderHandle::index)
      .function("checkBaseChunk", &BundleDecoderHandle::checkBaseChunk)
      .function("setBaseMesh", &BundleDecoderHandle::setBaseMesh)
      .function("hasBase", &BundleDecoderHandle::hasBase)
      .function("streamsOfPatch", &BundleDecoderHandle::streamsOfPatch)
      .function("decodePatches", &BundleDecoderHandle::decodePatches)
      .function("meshVertexCount", &BundleDecoderHandle::meshVertexCount)
      .function("meshFaceCount", &BundleDecoderHandle::meshFaceCount)
      .function("feedPatch", &BundleDecoderHandle::feedPatch)
      .function("finishPatch", &BundleDecoderHandle::finishPatch)
      .function("dropPatch", &BundleDecoderHandle::dropPatch)
      .function("bytesReceived", &BundleDecoderHandle::bytesReceived)
      .function("patchFinished", &BundleDecoderHandle::patchFinished)
      .function("vertexCount", &BundleDecoderHandle::vertexCount)
      .function("faceCount", &BundleDecoderHandle::faceCount)
      .function("decode", &BundleDecoderHandle::decode)
      .function("depth", &BundleDecoderHandle::depth)
      .function("positions", &BundleDecoderHandle::positions)
      .function("positions64", &BundleDecoderHandle::positions64)
      .function("normals", &BundleDecoderHandle::normals)
      .function("indices", &BundleDecoderHandle::indices)
      .function("patchIds", &BundleDecoderHandle::patchIds);

  emscripten::class_<HierarchyHandle>("Hierarchy")
      .constructor<uint32_t, const val&, int>()
      .function("error", &HierarchyHandle::error)
      .function("levels", &HierarchyHandle::levels)
      .function("vertexCount", &HierarchyHandle::vertexCount)
      .function("faceCount", &HierarchyHandle::faceCount)
      .function("edgeCount", &HierarchyHandle::edgeCount)
      .function("faces", &HierarchyHandle::faces)
      .function("edges", &HierarchyHandle::edges);
}
