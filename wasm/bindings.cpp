// JavaScript bindings of the decoder side (embind). Failures are returned as messages,
// never thrown across the boundary: index.mjs turns them into JavaScript errors.
#include <emscripten/bind.h>
#include <emscripten/val.h>
#include <malloc.h>

#include <algorithm>
#include <array>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "core/crc32.h"
#include "geometry.h"
#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "patchwave/decode.h"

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

// A JavaScript array of f(x) for each x of `items`.
template <class Items, class F>
val arrayOf(const Items& items, F&& f) {
  val out = val::array();
  for (const auto& x : items) out.call<void>("push", f(x));
  return out;
}

template <class T>
val numbers(const std::array<T, 3>& a) {
  return arrayOf(a, [](T x) { return x; });
}

template <class T>
val box(const std::array<T, 3>& min, const std::array<T, 3>& max) {
  val out = val::object();
  out.set("min", numbers(min));
  out.set("max", numbers(max));
  return out;
}

// A byte count from JavaScript: Infinity (or anything past 2^64) is every byte.
uint64_t byteCount(double n) {
  if (!(n < 18446744073709551616.0)) return UINT64_MAX;
  return n > 0 ? uint64_t(n) : 0;
}

// {error}: how every call that returns an object reports a failure.
val errorObject(const std::string& message) {
  val out = val::object();
  out.set("error", message);
  return out;
}

const char* chunkKindName(pw::ChunkKind kind) {
  switch (kind) {
    case pw::ChunkKind::kBase:
      return "base";
    case pw::ChunkKind::kPatchStream:
      return "patch";
    case pw::ChunkKind::kSeamStream:
      return "seam";
    case pw::ChunkKind::kExactMesh:
      return "exact";
  }
  return "unknown";
}

val chunkObject(const pw::ChunkRecord& c) {
  val out = val::object();
  out.set("kind", std::string(chunkKindName(c.kind)));
  out.set("crc32", c.crc32);
  out.set("offset", double(c.offset));
  out.set("length", double(c.length));
  return out;
}

// Stream s's record with its chunk's range and CRC (seams: the two patches they join).
val streamObject(const pw::BundleIndex& x, uint32_t s) {
  const pw::StreamRecord& p = x.stream(s);
  const pw::ChunkRecord& chunk = x.chunks[p.chunk];
  val out = val::object();
  out.set("stream", s);
  out.set("kind", std::string(s < x.patches.size() ? "patch" : "seam"));
  out.set("chunk", p.chunk);
  out.set("offset", double(chunk.offset));
  out.set("length", double(chunk.length));
  out.set("crc32", chunk.crc32);
  out.set("cluster", p.cluster);
  out.set("filter", p.filter);
  out.set("normalShift", p.normalShift);
  out.set("flags", p.flags);
  out.set("complete", (p.flags & pw::kStreamComplete) != 0);
  out.set("step", p.step);
  out.set("box", box(p.boxMin, p.boxMax));
  val cone = val::object();
  cone.set("axis", numbers(p.coneAxis));
  cone.set("cos", p.coneCos);
  out.set("cone", cone);
  out.set("truncation", arrayOf(p.truncation, [](const pw::TruncationRecord& t) {
            val point = val::object();
            point.set("bytes", t.bytes);
            point.set("rmsError", t.rmsError);
            point.set("maxError", t.maxError);
            return point;
          }));
  if (s >= x.patches.size()) out.set("patches", arrayOf(p.patches, [](uint32_t q) { return q; }));
  return out;
}

// The exact mesh's record (null when there is none): where it is, its precision, size and
// error against the input; a tail's chunk range and CRC.
val exactObject(const pw::BundleIndex& x) {
  if (x.exact.kind == pw::ExactKind::kAbsent) return val::null();
  val out = val::object();
  out.set("kind", std::string(x.exact.kind == pw::ExactKind::kTail ? "tail" : "base"));
  out.set("positionBits", x.exact.positionBits);
  out.set("vertices", x.exact.vertices);
  out.set("faces", x.exact.faces);
  out.set("rms", x.exact.rms);
  if (const pw::ChunkRecord* tail = x.exactTail()) {
    out.set("chunk", uint32_t(x.chunks.size() - 1));
    out.set("offset", double(tail->offset));
    out.set("length", double(tail->length));
    out.set("crc32", tail->crc32);
  }
  return out;
}

// The index as a plain object (u64 fields as numbers: exact below 2^53).
val indexObject(const pw::BundleIndex& x) {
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
  out.set("box", box(x.boxMin, x.boxMax));
  out.set("remeshRms", x.remeshRms);
  out.set("remeshHausdorff", x.remeshHausdorff);
  out.set("exact", exactObject(x));
  out.set("chunks", arrayOf(x.chunks, chunkObject));
  val patches = val::array(), seams = val::array();
  for (uint32_t s = 0; s < x.streamCount(); ++s)
    (s < x.patches.size() ? patches : seams).call<void>("push", streamObject(x, s));
  out.set("seams", seams);
  out.set("fetchOrder", arrayOf(x.fetchOrder, [](const pw::FetchStep& f) {
            val step = val::object();
            step.set("stream", f.stream);
            step.set("bytes", f.bytes);
            return step;
          }));
  val partition = val::global("Uint32Array").new_(x.patchOfBaseFace.size());
  partition.call<void>("set", val(emscripten::typed_memory_view(x.patchOfBaseFace.size(), x.patchOfBaseFace.data())));
  out.set("patchOfBaseFace", partition);
  val creases = val::global("Uint32Array").new_(x.creaseEdges.size());
  creases.call<void>("set", val(emscripten::typed_memory_view(x.creaseEdges.size(), x.creaseEdges.data())));
  out.set("creaseEdges", creases);  // base edge numbers (Hierarchy's), increasing
  out.set("extensionTags", arrayOf(x.extensions, [](const pw::ExtensionSection& e) { return e.tag; }));
  out.set("patches", patches);
  return out;
}

// What whole-file feeding reports: the damaged streams, one note each, the bytes used.
val reportObject(const pw::DecodeReport& report) {
  val out = val::object();
  out.set("damaged", arrayOf(report.damagedStreams, [](uint32_t s) { return s; }));
  out.set("notes", arrayOf(report.notes, [](const std::string& note) { return note; }));
  out.set("bytesUsed", double(report.bytesUsed));
  return out;
}

// {size} or {error}: how many bytes header and index take, from the first bytes.
val headerAndIndexSize(const val& bytes) {
  const std::vector<uint8_t> data = fromTypedArray<uint8_t>(bytes);
  auto size = pw::bundleHeaderAndIndexSize(data.data(), data.size());
  if (!size.ok()) return errorObject(size.status().message());
  val out = val::object();
  out.set("size", double(*size));
  return out;
}

// What a bundle's first bytes tell before its index is whole (pw::readBundlePrefix):
// {needed, headerAndIndexSize, fileSize, base: {offset, length, crc32} or null} or {error}.
val bundlePrefix(const val& bytes) {
  const std::vector<uint8_t> data = fromTypedArray<uint8_t>(bytes);
  auto prefix = pw::readBundlePrefix(data.data(), data.size());
  if (!prefix.ok()) return errorObject(prefix.status().message());
  val out = val::object();
  out.set("needed", double(prefix->needed));
  out.set("headerAndIndexSize", double(prefix->headerAndIndexSize));
  out.set("fileSize", double(prefix->fileSize));
  out.set("base", prefix->hasBase ? chunkObject(prefix->base) : val::null());
  return out;
}

double crc32(const val& bytes) {
  const std::vector<uint8_t> data = fromTypedArray<uint8_t>(bytes);
  return pw::crc32(data.data(), data.size());
}

// {offset, length} of the Draco bitstream inside a base chunk's bytes, or {error}.
val baseChunkDraco(const val& bytes) {
  const std::vector<uint8_t> data = fromTypedArray<uint8_t>(bytes);
  auto draco = pw::baseChunkDraco(data.data(), data.size());
  if (!draco.ok()) return errorObject(draco.status().message());
  val out = val::object();
  out.set("offset", double(draco->data - data.data()));
  out.set("length", double(draco->size));
  return out;
}

// Bytes per stream that `budget` buys along a fetch order (Uint32Array of stream, bytes
// pairs) over `streams` streams; `allowed` (Uint8Array, one flag a stream, or null).
val fetchGrants(const val& order, uint32_t streams, double budget, const val& allowed) {
  const std::vector<uint32_t> flat = fromTypedArray<uint32_t>(order);
  std::vector<pw::FetchStep> steps(flat.size() / 2);
  for (size_t k = 0; k < steps.size(); ++k) steps[k] = {flat[2 * k], flat[2 * k + 1]};
  std::vector<uint8_t> flags;
  if (!allowed.isNull() && !allowed.isUndefined()) fromTypedArray(allowed, &flags);
  const std::vector<uint64_t> grant =
      pw::fetchGrants(steps, streams, byteCount(budget), allowed.isNull() || allowed.isUndefined() ? nullptr : &flags);
  return arrayOf(grant, [](uint64_t n) { return double(n); });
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
      adopt(std::move(opened).value());
      return "";
    });
  }

  // A whole file in memory, or its first bytes (pw::openBundleFile): {offset, length} of
  // the base's Draco bitstream in it, or {error}. The file stays here for feedFile(),
  // once the caller has decoded the Draco bytes and set the base mesh.
  val openFile(const val& bytes) {
    val out = val::object();
    const std::string error = guarded([&]() -> std::string {
      fromTypedArray(bytes, &file_);
      auto opened = pw::openBundleFile(file_.data(), file_.size());
      if (!opened.ok()) return opened.status().message();
      out.set("offset", double(opened->baseDraco.data - file_.data()));
      out.set("length", double(opened->baseDraco.size));
      adopt(std::move(opened->decoder));
      return "";
    });
    return error.empty() ? out : errorObject(error);
  }

  // Feeds every stream as far as the file opened by openFile() goes (pw::feedBundleFile):
  // {damaged, notes, bytesUsed} or {error}.
  val feedFile() {
    pw::DecodeReport report;
    const std::string error = guarded([&]() -> std::string {
      if (!hasBase()) return "no base mesh yet";
      const pw::Status status = pw::feedBundleFile(&*decoder_, file_.data(), file_.size(), &report);
      std::vector<uint8_t>().swap(file_);
      return status.ok() ? "" : status.message();
    });
    return error.empty() ? reportObject(report) : errorObject(error);
  }

  val index() const { return decoder_ ? indexObject(decoder_->index()) : val::null(); }

  // The base chunk's {offset, length, crc32} in the file.
  val baseRange() const { return decoder_ ? chunkObject(decoder_->index().chunks[0]) : val::null(); }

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
    return error.empty() ? out : errorObject(error);
  }

  // {offset, length} of the Draco bitstream in the exact tail's chunk, or {error}: the
  // chunk's length and CRC checked against the index.
  val checkExactChunk(const val& bytes) {
    val out = val::object();
    std::string error = guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      fromTypedArray(bytes, &scratch_);
      auto draco = pw::exactTailDraco(decoder_->index(), scratch_.data(), scratch_.size());
      if (!draco.ok()) return draco.status().message();
      out.set("offset", double(draco->data - scratch_.data()));
      out.set("length", double(draco->size));
      return "";
    });
    return error.empty() ? out : errorObject(error);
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
      clearGeometry();
      return "";
    });
  }

  bool hasBase() const { return decoder_ && decoder_->hasBase(); }

  // The streams patch `patch` needs (its own, then its seams'), as an array.
  val streamsOfPatch(uint32_t patch) const {
    if (!hasBase()) return val::array();
    return arrayOf(decoder_->streamsOfPatch(patch), [](uint32_t s) { return s; });
  }

  std::string feedStream(uint32_t stream, const val& bytes) {
    return guarded([&]() -> std::string {
      if (!decoder_) return "no bundle is open";
      fromTypedArray(bytes, &scratch_);
      return decoder_->feedStream(stream, scratch_.data(), scratch_.size()).message();
    });
  }

  std::string finishStream(uint32_t stream) {
    return guarded(
        [&]() -> std::string { return decoder_ ? decoder_->finishStream(stream).message() : "no bundle is open"; });
  }

  std::string dropStream(uint32_t stream) {
    return guarded(
        [&]() -> std::string { return decoder_ ? decoder_->dropStream(stream).message() : "no bundle is open"; });
  }

  double streamBytesReceived(uint32_t stream) const { return decoder_ ? double(decoder_->bytesReceived(stream)) : 0; }
  bool streamFinished(uint32_t stream) const { return decoder_ && decoder_->finished(stream); }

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
  // Per patch, the depth its decoded details reach: 1 + the deepest level with a nonzero
  // detail among the coefficients of its streams (its own and its seams'), 0 with none.
  val patchDetailDepths() const {
    if (!hasBase()) return val::global("Int32Array").new_(0);
    std::vector<int32_t> depth(decoder_->index().patches.size(), 0);
    const pw::Hierarchy& h = decoder_->hierarchy();
    const pw::PatchLayout& layout = decoder_->layout();
    const std::vector<pw::Vec3> details = decoder_->details();
    const uint32_t base = h.vertexCount(0);
    for (int j = 0; j < h.levels(); ++j)
      for (uint32_t v = h.vertexCount(j); v < h.vertexCount(j + 1); ++v) {
        if (details[v - base].isZero()) continue;
        const uint32_t s = layout.owner(v - base);
        for (const uint32_t p :
             layout.isSeamStream(s) ? layout.seam(s - layout.patchCount()).patch : std::array<uint32_t, 2>{s, s})
          depth[p] = std::max(depth[p], j + 1);
      }
    val out = val::global("Int32Array").new_(depth.size());
    out.call<void>("set", val(emscripten::typed_memory_view(depth.size(), depth.data())));
    return out;
  }

  // The ends of each non-base vertex's parent edge (2 a vertex, vertices V0 .. of the
  // finest level in order): a vertex of level j + 1 lies at the middle of edge e of level j.
  val vertexParents() const {
    if (!hasBase()) return val::null();
    const pw::Hierarchy& h = decoder_->hierarchy();
    val out = val::global("Uint32Array").new_(2 * (h.vertexCount(h.levels()) - h.vertexCount(0)));
    std::vector<uint32_t> ends;
    for (int j = 0; j < h.levels(); ++j) {
      ends.resize(2 * size_t(h.edgeCount(j)));
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        ends[2 * e] = h.edge(j, e).vertex[0];
        ends[2 * e + 1] = h.edge(j, e).vertex[1];
      }
      out.call<void>("set", val(emscripten::typed_memory_view(ends.size(), ends.data())),
                     2 * (h.vertexCount(j) - h.vertexCount(0)));
    }
    return out;
  }

  uint32_t meshVertexCount() const { return uint32_t(mesh_.positions.size()); }
  uint32_t meshFaceCount() const { return uint32_t(mesh_.triangles.size()); }

  // Vertex and face counts of a level (0 before the base mesh, or for a level out of range).
  uint32_t vertexCount(int level) const {
    return hasBase() && level >= 0 && level <= decoder_->hierarchy().levels() ? decoder_->hierarchy().vertexCount(level)
                                                                              : 0;
  }
  uint32_t faceCount(int level) const {
    return hasBase() && level >= 0 && level <= decoder_->hierarchy().levels() ? decoder_->hierarchy().faceCount(level)
                                                                              : 0;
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
  // The decoder of an opened bundle, and the patch of each base face for patchIds().
  void adopt(pw::BundleDecoder&& decoder) {
    decoder_.emplace(std::move(decoder));
    const pw::BundleIndex& index = decoder_->index();
    baseFacePatch_.assign(index.patchOfBaseFace.begin(), index.patchOfBaseFace.end());
  }

  void clearGeometry() {
    mesh_ = pw::TriMesh{};
    depth_ = -1;
    std::vector<float>().swap(positions_);
    std::vector<float>().swap(normals_);
    std::vector<uint16_t>().swap(patchIds_);
  }

  std::optional<pw::BundleDecoder> decoder_;
  std::vector<uint8_t> scratch_;         // input bytes, reused so that feeding does not churn the heap
  std::vector<uint8_t> file_;            // a whole file between openFile() and feedFile()
  std::vector<uint16_t> baseFacePatch_;  // patch ids beyond 65535 wrap in patchIds()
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
      for (size_t i = 0; i < triangles.size(); ++i) triangles[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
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
  emscripten::function("bundlePrefix", &bundlePrefix);
  emscripten::function("crc32", &crc32);
  emscripten::function("baseChunkDraco", &baseChunkDraco);
  emscripten::function("fetchGrants", &fetchGrants);
  emscripten::function("heapInUse", &heapInUse);

  emscripten::class_<BundleDecoderHandle>("BundleDecoder")
      .constructor<>()
      .function("open", &BundleDecoderHandle::open)
      .function("openFile", &BundleDecoderHandle::openFile)
      .function("feedFile", &BundleDecoderHandle::feedFile)
      .function("index", &BundleDecoderHandle::index)
      .function("baseRange", &BundleDecoderHandle::baseRange)
      .function("checkBaseChunk", &BundleDecoderHandle::checkBaseChunk)
      .function("checkExactChunk", &BundleDecoderHandle::checkExactChunk)
      .function("setBaseMesh", &BundleDecoderHandle::setBaseMesh)
      .function("hasBase", &BundleDecoderHandle::hasBase)
      .function("streamsOfPatch", &BundleDecoderHandle::streamsOfPatch)
      .function("decodePatches", &BundleDecoderHandle::decodePatches)
      .function("patchDetailDepths", &BundleDecoderHandle::patchDetailDepths)
      .function("vertexParents", &BundleDecoderHandle::vertexParents)
      .function("meshVertexCount", &BundleDecoderHandle::meshVertexCount)
      .function("meshFaceCount", &BundleDecoderHandle::meshFaceCount)
      .function("feedStream", &BundleDecoderHandle::feedStream)
      .function("finishStream", &BundleDecoderHandle::finishStream)
      .function("dropStream", &BundleDecoderHandle::dropStream)
      .function("streamBytesReceived", &BundleDecoderHandle::streamBytesReceived)
      .function("streamFinished", &BundleDecoderHandle::streamFinished)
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
