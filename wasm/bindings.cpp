// JavaScript bindings of the decoder side: plain C exports, their results tagged values
// (values.h) that index.mjs reads back. Failures are returned as messages, never thrown
// across the boundary: index.mjs turns them into JavaScript errors.
//
// JavaScript hands bytes in through two input buffers (pw_input), then calls the export
// that reads them; every export that answers more than a number writes the answer to one
// result buffer and returns its address, valid until the next call.
#include <emscripten/emscripten.h>
#include <malloc.h>

#include <algorithm>
#include <array>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "core/crc32.h"
#include "core/message.h"
#include "geometry.h"
#include "hierarchy/hierarchy.h"
#include "patch/patches.h"
#include "patchwave/decode.h"
#include "values.h"

namespace pw = patchwave;
using patchwave_wasm::Values;

namespace {

// The decoder's size limit (decode.h) keeps a hierarchy inside 32-bit WebAssembly memory.
constexpr uint64_t kMaxFinestFaces = pw::kMaxDecodedFaces;

std::vector<uint8_t> input[2];  // bytes from JavaScript (pw_input)
std::vector<uint8_t> result;    // the last answer (values.h)

// Input is consumed by the call that reads it: its memory goes back to the allocator, so
// that heapInUse() counts what bundles hold.
void releaseInput() {
  for (std::vector<uint8_t>& bytes : input) std::vector<uint8_t>().swap(bytes);
}

template <class T>
std::vector<T> inputAs(int slot) {
  const std::vector<uint8_t>& bytes = input[slot];
  std::vector<T> out(bytes.size() / sizeof(T));
  std::copy_n(bytes.data(), out.size() * sizeof(T), reinterpret_cast<uint8_t*>(out.data()));
  return out;
}

// The module is built without C++ exceptions (a third less code). A failed allocation
// cannot unwind C++ frames then: the new handler calls out to JavaScript, which throws an
// error that leaves the exported call at once, and index.mjs gives up the bundle or
// hierarchy it was working on (its state is unknown) and reports `patchwave: out of
// memory`. In the standalone module EM_JS makes an import, env.pw_out_of_memory, that
// index.mjs gives (with this body; Emscripten drops the one here).
EM_JS(void, pw_out_of_memory, (), { throw new Error('patchwave: out of memory'); });
const bool kNewHandler = (std::set_new_handler(pw_out_of_memory), true);

// An answer written by `body` (a Values writer), or {error} when it returns a message.
template <class F>
const uint8_t* answer(F&& body) {
  Values out(&result);
  const std::string error = body(out);
  releaseInput();
  if (!error.empty()) {
    Values failed(&result);
    failed.object();
    failed.key("error").string(error);
    failed.end();
  }
  return result.data();
}

// A message as the answer ("" when all went well).
const uint8_t* message(const std::string& text) {
  releaseInput();
  Values out(&result);
  out.string(text);
  return result.data();
}

// A byte count from JavaScript: Infinity (or anything past 2^64) is every byte.
uint64_t byteCount(double n) {
  if (!(n < 18446744073709551616.0)) return UINT64_MAX;
  return n > 0 ? uint64_t(n) : 0;
}

template <class T>
void box(Values& out, const std::array<T, 3>& min, const std::array<T, 3>& max) {
  out.object();
  out.key("min").numbers(min);
  out.key("max").numbers(max);
  out.end();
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

void chunkObject(Values& out, const pw::ChunkRecord& c) {
  out.object();
  out.key("kind").string(chunkKindName(c.kind));
  out.key("crc32").number(c.crc32);
  out.key("offset").number(double(c.offset));
  out.key("length").number(double(c.length));
  out.end();
}

// {offset, length} of a Draco bitstream inside `bytes`.
void dracoRange(Values& out, const pw::BytesView& draco, const uint8_t* bytes) {
  out.object();
  out.key("offset").number(double(draco.data - bytes));
  out.key("length").number(double(draco.size));
  out.end();
}

// Stream s's record with its chunk's range and CRC (seams: the two patches they join).
void streamObject(Values& out, const pw::BundleIndex& x, uint32_t s) {
  const pw::StreamRecord& p = x.stream(s);
  const pw::ChunkRecord& chunk = x.chunks[p.chunk];
  out.object();
  out.key("stream").number(s);
  out.key("kind").string(s < x.patches.size() ? "patch" : "seam");
  out.key("chunk").number(p.chunk);
  out.key("offset").number(double(chunk.offset));
  out.key("length").number(double(chunk.length));
  out.key("crc32").number(chunk.crc32);
  out.key("cluster").number(p.cluster);
  out.key("filter").number(p.filter);
  out.key("normalShift").number(p.normalShift);
  out.key("flags").number(p.flags);
  out.key("complete").boolean((p.flags & pw::kStreamComplete) != 0);
  out.key("step").number(p.step);
  box(out.key("box"), p.boxMin, p.boxMax);
  out.key("cone").object();
  out.key("axis").numbers(p.coneAxis);
  out.key("cos").number(p.coneCos);
  out.end();
  out.key("truncation").array();
  for (const pw::TruncationRecord& t : p.truncation) {
    out.object();
    out.key("bytes").number(t.bytes);
    out.key("rmsError").number(t.rmsError);
    out.key("maxError").number(t.maxError);
    out.end();
  }
  out.end();
  if (s >= x.patches.size()) out.key("patches").numbers(p.patches);
  out.end();
}

// The exact mesh's record (null when there is none): where it is, its precision, size and
// error against the input; a tail's chunk range and CRC.
void exactObject(Values& out, const pw::BundleIndex& x) {
  if (x.exact.kind == pw::ExactKind::kAbsent) return out.null();
  out.object();
  out.key("kind").string(x.exact.kind == pw::ExactKind::kTail ? "tail" : "base");
  out.key("positionBits").number(x.exact.positionBits);
  out.key("vertices").number(x.exact.vertices);
  out.key("faces").number(x.exact.faces);
  out.key("rms").number(x.exact.rms);
  if (const pw::ChunkRecord* tail = x.exactTail()) {
    out.key("chunk").number(uint32_t(x.chunks.size() - 1));
    out.key("offset").number(double(tail->offset));
    out.key("length").number(double(tail->length));
    out.key("crc32").number(tail->crc32);
  }
  out.end();
}

// The index as a plain object (u64 fields as numbers: exact below 2^53).
void indexObject(Values& out, const pw::BundleIndex& x) {
  out.object();
  out.key("versionMajor").number(x.versionMajor);
  out.key("versionMinor").number(x.versionMinor);
  out.key("flags").number(x.flags);
  out.key("fileSize").number(double(x.fileSize));
  out.key("inputVertices").number(x.inputVertices);
  out.key("inputFaces").number(x.inputFaces);
  out.key("baseVertices").number(x.baseVertices);
  out.key("baseFaces").number(x.baseFaces);
  out.key("levels").number(x.levels);
  box(out.key("box"), x.boxMin, x.boxMax);
  out.key("remeshRms").number(x.remeshRms);
  out.key("remeshHausdorff").number(x.remeshHausdorff);
  exactObject(out.key("exact"), x);
  out.key("chunks").array();
  for (const pw::ChunkRecord& c : x.chunks) chunkObject(out, c);
  out.end();
  out.key("seams").array();
  for (uint32_t s = uint32_t(x.patches.size()); s < x.streamCount(); ++s) streamObject(out, x, s);
  out.end();
  out.key("fetchOrder").array();
  for (const pw::FetchStep& f : x.fetchOrder) {
    out.object();
    out.key("stream").number(f.stream);
    out.key("bytes").number(f.bytes);
    out.end();
  }
  out.end();
  out.key("patchOfBaseFace").copy(x.patchOfBaseFace);
  out.key("creaseEdges").copy(x.creaseEdges);  // base edge numbers (Hierarchy's), increasing
  out.key("extensionTags").array();
  for (const pw::ExtensionSection& e : x.extensions) out.number(e.tag);
  out.end();
  out.key("patches").array();
  for (uint32_t s = 0; s < x.patches.size(); ++s) streamObject(out, x, s);
  out.end();
  out.end();
}

// What whole-file feeding reports: the damaged streams, one note each, the bytes used.
void reportObject(Values& out, const pw::DecodeReport& report) {
  out.object();
  out.key("damaged").numbers(report.damagedStreams);
  out.key("notes").array();
  for (const std::string& note : report.notes) out.string(note);
  out.end();
  out.key("bytesUsed").number(double(report.bytesUsed));
  out.end();
}

class BundleDecoderHandle {
 public:
  std::string open() {
    const std::vector<uint8_t>& bytes = input[0];
    auto opened = pw::BundleDecoder::open(bytes.data(), bytes.size());
    if (!opened.ok()) return opened.status().message();
    adopt(std::move(opened).value());
    return "";
  }

  // A whole file in memory, or its first bytes (pw::openBundleFile): {offset, length} of
  // the base's Draco bitstream in it, or {error}. The file stays here for feedFile(),
  // once the caller has decoded the Draco bytes and set the base mesh.
  std::string openFile(Values& out) {
    file_.swap(input[0]);
    auto opened = pw::openBundleFile(file_.data(), file_.size());
    if (!opened.ok()) return opened.status().message();
    dracoRange(out, opened->baseDraco, file_.data());
    adopt(std::move(opened->decoder));
    return "";
  }

  // Feeds every stream as far as the file opened by openFile() goes (pw::feedBundleFile):
  // {damaged, notes, bytesUsed} or {error}.
  std::string feedFile(Values& out) {
    if (!hasBase()) return "no base mesh yet";
    pw::DecodeReport report;
    const pw::Status status = pw::feedBundleFile(&*decoder_, file_.data(), file_.size(), &report);
    std::vector<uint8_t>().swap(file_);
    if (!status.ok()) return status.message();
    reportObject(out, report);
    return "";
  }

  std::string index(Values& out) const {
    if (!decoder_) return "no bundle is open";
    indexObject(out, decoder_->index());
    return "";
  }

  // The base chunk's {offset, length, crc32} in the file.
  std::string baseRange(Values& out) const {
    if (!decoder_) return "no bundle is open";
    chunkObject(out, decoder_->index().chunks[0]);
    return "";
  }

  // {offset, length} of the Draco bitstream inside the base chunk, or {error}. Checks
  // the chunk's length and CRC against the index first.
  std::string checkBaseChunk(Values& out) const {
    if (!decoder_) return "no bundle is open";
    const std::vector<uint8_t>& bytes = input[0];
    const pw::ChunkRecord& chunk = decoder_->index().chunks[0];
    if (bytes.size() != chunk.length)
      return pw::str("base chunk: ", bytes.size(), " bytes, the index says ", chunk.length);
    if (pw::crc32(bytes.data(), bytes.size()) != chunk.crc32) return "base chunk: CRC mismatch";
    auto draco = pw::baseChunkDraco(bytes.data(), bytes.size());
    if (!draco.ok()) return draco.status().message();
    dracoRange(out, *draco, bytes.data());
    return "";
  }

  // {offset, length} of the Draco bitstream in the exact tail's chunk, or {error}: the
  // chunk's length and CRC checked against the index.
  std::string checkExactChunk(Values& out) const {
    if (!decoder_) return "no bundle is open";
    const std::vector<uint8_t>& bytes = input[0];
    auto draco = pw::exactTailDraco(decoder_->index(), bytes.data(), bytes.size());
    if (!draco.ok()) return draco.status().message();
    dracoRange(out, *draco, bytes.data());
    return "";
  }

  // The base mesh as Draco decoded it: float32 x, y, z per vertex (input 0), 3 indices
  // per face (input 1).
  std::string setBaseMesh() {
    if (!decoder_) return "no bundle is open";
    const std::vector<float> p = inputAs<float>(0);
    const std::vector<uint32_t> f = inputAs<uint32_t>(1);
    if (p.size() % 3 != 0 || f.size() % 3 != 0)
      return pw::str("base mesh: array lengths ", p.size(), " and ", f.size(), " are not multiples of 3");
    pw::TriMesh base;
    base.positions = std::vector<pw::Vec3>(p.size() / 3);
    for (size_t v = 0; v < base.positions.size(); ++v)  // float to double, as native decoding does
      base.positions[v] = pw::Vec3(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
    base.triangles = std::vector<pw::Triangle>(f.size() / 3);
    for (size_t t = 0; t < base.triangles.size(); ++t) base.triangles[t] = {f[3 * t], f[3 * t + 1], f[3 * t + 2]};
    const pw::Status status = decoder_->setBaseMesh(base);
    if (!status.ok()) return status.message();
    clearGeometry();
    return "";
  }

  bool hasBase() const { return decoder_ && decoder_->hasBase(); }

  // The streams patch `patch` needs (its own, then its seams'), as an array.
  std::string streamsOfPatch(Values& out, uint32_t patch) const {
    if (!hasBase()) return out.array(), out.end(), "";
    out.numbers(decoder_->streamsOfPatch(patch));
    return "";
  }

  std::string feedStream(uint32_t stream) {
    if (!decoder_) return "no bundle is open";
    return decoder_->feedStream(stream, input[0].data(), input[0].size()).message();
  }

  std::string finishStream(uint32_t stream) {
    return decoder_ ? decoder_->finishStream(stream).message() : "no bundle is open";
  }

  std::string dropStream(uint32_t stream) {
    return decoder_ ? decoder_->dropStream(stream).message() : "no bundle is open";
  }

  double streamBytesReceived(uint32_t stream) const { return decoder_ ? double(decoder_->bytesReceived(stream)) : 0; }
  bool streamFinished(uint32_t stream) const { return decoder_ && decoder_->finished(stream); }

  // Synthesises the surface with a depth per patch (Int32Array in input 0; -1 or missing:
  // the finest), stitched where neighbours differ, and fills the output arrays.
  std::string decodePatches(int depth) {
    if (!hasBase()) return "no base mesh yet";
    pw::MeshRequest request;
    request.patchDepth = inputAs<int>(0);
    request.depth = depth;
    clearGeometry();
    auto decoded = decoder_->mesh(request);
    if (!decoded.ok()) return decoded.status().message();
    mesh_ = std::move(decoded->mesh);
    depth_ = -1;
    pw::floatPositions(mesh_.positions, &positions_);
    pw::areaWeightedNormals(mesh_.positions, mesh_.triangles, &normals_);
    patchIds_ = std::vector<uint16_t>(mesh_.positions.size());
    std::vector<uint8_t> seen(mesh_.positions.size(), 0);
    for (size_t f = 0; f < mesh_.triangles.size(); ++f)
      for (const uint32_t v : mesh_.triangles[f])
        if (!seen[v]) {
          seen[v] = 1;
          patchIds_[v] = uint16_t(decoded->facePatch[f]);
        }
    return "";
  }

  // Per patch, the depth its decoded details reach: 1 + the deepest level with a nonzero
  // detail among the coefficients of its streams (its own and its seams'), 0 with none.
  std::string patchDetailDepths(Values& out) const {
    if (!hasBase()) return out.copy<int32_t>(nullptr, 0), "";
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
    out.copy(depth);
    return "";
  }

  // The ends of each non-base vertex's parent edge (2 a vertex, vertices V0 .. of the
  // finest level in order): a vertex of level j + 1 lies at the middle of edge e of level j.
  std::string vertexParents(Values& out) const {
    if (!hasBase()) return out.null(), "";
    const pw::Hierarchy& h = decoder_->hierarchy();
    std::vector<uint32_t> ends;
    ends.reserve(2 * size_t(h.vertexCount(h.levels()) - h.vertexCount(0)));
    for (int j = 0; j < h.levels(); ++j)
      for (uint32_t e = 0; e < h.edgeCount(j); ++e) {
        ends.push_back(h.edge(j, e).vertex[0]);
        ends.push_back(h.edge(j, e).vertex[1]);
      }
    out.copy(ends);
    return "";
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
    if (!hasBase()) return "no base mesh yet";
    const int levels = decoder_->hierarchy().levels();
    if (depth < -1 || depth > levels) return pw::str("depth ", depth, " out of range (0..", levels, ", or -1)");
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
  }

  int depth() const { return depth_; }

  // Views on module memory of the last decode(): valid until the next call that may grow it.
  void surface(Values& out) const {
    out.object();
    out.key("positions").view(positions_.data(), positions_.size());
    out.key("normals").view(normals_.data(), normals_.size());
    out.key("indices").view(reinterpret_cast<const uint32_t*>(mesh_.triangles.data()), mesh_.triangles.size() * 3);
    out.key("patchIds").view(patchIds_.data(), patchIds_.size());
    out.key("positions64").view(reinterpret_cast<const double*>(mesh_.positions.data()), mesh_.positions.size() * 3);
    out.end();
  }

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
  std::vector<uint8_t> file_;            // a whole file between openFile() and feedFile()
  std::vector<uint16_t> baseFacePatch_;  // patch ids beyond 65535 wrap in patchIds()
  pw::TriMesh mesh_;
  int depth_ = -1;
  std::vector<float> positions_, normals_;
  std::vector<uint16_t> patchIds_;
};

class HierarchyHandle {
 public:
  // Faces: uint32 indices, 3 a face, in input 0.
  HierarchyHandle(uint32_t baseVertexCount, int levels) { error_ = build(baseVertexCount, levels); }

  const std::string& error() const { return error_; }
  int levels() const { return hierarchy_.levels(); }
  uint32_t vertexCount(int j) const { return valid(j) ? hierarchy_.vertexCount(j) : 0; }
  uint32_t faceCount(int j) const { return valid(j) ? hierarchy_.faceCount(j) : 0; }
  uint32_t edgeCount(int j) const { return valid(j) ? hierarchy_.edgeCount(j) : 0; }
  // A view on module memory: valid until the next call that may grow memory.
  std::string faces(Values& out, int j) const {
    if (!valid(j)) return out.null(), "";
    const auto& f = hierarchy_.faces(j);
    out.view(reinterpret_cast<const uint32_t*>(f.data()), f.size() * 3);
    return "";
  }
  std::string edges(Values& out, int j) const {
    if (!valid(j)) return out.null(), "";
    std::vector<uint32_t> flat;
    flat.reserve(size_t(hierarchy_.edgeCount(j)) * 2);
    for (uint32_t e = 0; e < hierarchy_.edgeCount(j); ++e) {
      flat.push_back(hierarchy_.edge(j, e).vertex[0]);
      flat.push_back(hierarchy_.edge(j, e).vertex[1]);
    }
    out.copy(flat);
    return "";
  }

 private:
  std::string build(uint32_t baseVertexCount, int levels) {
    const std::vector<uint32_t> flat = inputAs<uint32_t>(0);
    if (flat.size() % 3 != 0) return pw::str("face index array length ", flat.size(), " is not a multiple of 3");
    if (levels >= 0 && levels <= pw::kMaxLevels && (uint64_t(flat.size() / 3) << (2 * levels)) > kMaxFinestFaces)
      return pw::tooManyDecodedFaces(uint64_t(flat.size() / 3) << (2 * levels), levels);
    std::vector<pw::Triangle> triangles(flat.size() / 3);
    for (size_t i = 0; i < triangles.size(); ++i) triangles[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
    auto built = pw::Hierarchy::build(baseVertexCount, triangles, levels);
    if (!built.ok()) return built.status().message();
    hierarchy_ = std::move(built).value();
    return "";
  }

  bool valid(int j) const { return error_.empty() && j >= 0 && j <= hierarchy_.levels(); }

  pw::Hierarchy hierarchy_ = {};
  std::string error_;
};

using Bundle = BundleDecoderHandle;

}  // namespace

#define PW_EXPORT extern "C" EMSCRIPTEN_KEEPALIVE

// `size` bytes of input buffer `slot` (0 or 1) for JavaScript to fill.
PW_EXPORT uint8_t* pw_input(int slot, uint32_t size) {
  input[slot].resize(size);
  return input[slot].data();
}

// {size} or {error}: how many bytes header and index take, from the first bytes (input 0).
PW_EXPORT const uint8_t* pw_header_and_index_size() {
  return answer([](Values& out) -> std::string {
    auto size = pw::bundleHeaderAndIndexSize(input[0].data(), input[0].size());
    if (!size.ok()) return size.status().message();
    out.object();
    out.key("size").number(double(*size));
    out.end();
    return "";
  });
}

// What a bundle's first bytes (input 0) tell before its index is whole (pw::readBundlePrefix):
// {needed, headerAndIndexSize, fileSize, base: {offset, length, crc32} or null} or {error}.
PW_EXPORT const uint8_t* pw_bundle_prefix() {
  return answer([](Values& out) -> std::string {
    auto prefix = pw::readBundlePrefix(input[0].data(), input[0].size());
    if (!prefix.ok()) return prefix.status().message();
    out.object();
    out.key("needed").number(double(prefix->needed));
    out.key("headerAndIndexSize").number(double(prefix->headerAndIndexSize));
    out.key("fileSize").number(double(prefix->fileSize));
    if (prefix->hasBase)
      chunkObject(out.key("base"), prefix->base);
    else
      out.key("base").null();
    out.end();
    return "";
  });
}

PW_EXPORT double pw_crc32() {
  const uint32_t crc = pw::crc32(input[0].data(), input[0].size());
  releaseInput();
  return crc;
}

// {offset, length} of the Draco bitstream inside a base chunk's bytes (input 0), or {error}.
PW_EXPORT const uint8_t* pw_base_chunk_draco() {
  return answer([](Values& out) -> std::string {
    auto draco = pw::baseChunkDraco(input[0].data(), input[0].size());
    if (!draco.ok()) return draco.status().message();
    dracoRange(out, *draco, input[0].data());
    return "";
  });
}

// Bytes per stream that `budget` buys along a fetch order (input 0: uint32 stream, bytes
// pairs) over `streams` streams; `allowed`: input 1 holds one flag a stream.
PW_EXPORT const uint8_t* pw_fetch_grants(uint32_t streams, double budget, int allowed) {
  return answer([&](Values& out) -> std::string {
    static_assert(sizeof(pw::FetchStep) == 8, "a step is its stream and bytes, as JavaScript lays them out");
    const std::vector<pw::FetchStep> steps = inputAs<pw::FetchStep>(0);
    out.numbers(pw::fetchGrants(steps, streams, byteCount(budget), allowed ? &input[1] : nullptr));
    return "";
  });
}

// Bytes the allocator hands out now (tests check that dispose() returns them).
PW_EXPORT double pw_heap_in_use() { return double(mallinfo().uordblks); }

PW_EXPORT Bundle* pw_bundle_new() { return new Bundle(); }
PW_EXPORT void pw_bundle_delete(Bundle* b) { delete b; }
PW_EXPORT const uint8_t* pw_bundle_open(Bundle* b) { return message(b->open()); }
PW_EXPORT const uint8_t* pw_bundle_open_file(Bundle* b) {
  return answer([&](Values& out) { return b->openFile(out); });
}
PW_EXPORT const uint8_t* pw_bundle_feed_file(Bundle* b) {
  return answer([&](Values& out) { return b->feedFile(out); });
}
PW_EXPORT const uint8_t* pw_bundle_index(Bundle* b) {
  return answer([&](Values& out) { return b->index(out); });
}
PW_EXPORT const uint8_t* pw_bundle_base_range(Bundle* b) {
  return answer([&](Values& out) { return b->baseRange(out); });
}
PW_EXPORT const uint8_t* pw_bundle_check_base_chunk(Bundle* b) {
  return answer([&](Values& out) { return b->checkBaseChunk(out); });
}
PW_EXPORT const uint8_t* pw_bundle_check_exact_chunk(Bundle* b) {
  return answer([&](Values& out) { return b->checkExactChunk(out); });
}
PW_EXPORT const uint8_t* pw_bundle_set_base_mesh(Bundle* b) { return message(b->setBaseMesh()); }
PW_EXPORT int pw_bundle_has_base(Bundle* b) { return b->hasBase(); }
PW_EXPORT const uint8_t* pw_bundle_streams_of_patch(Bundle* b, uint32_t patch) {
  return answer([&](Values& out) { return b->streamsOfPatch(out, patch); });
}
PW_EXPORT const uint8_t* pw_bundle_feed_stream(Bundle* b, uint32_t s) { return message(b->feedStream(s)); }
PW_EXPORT const uint8_t* pw_bundle_finish_stream(Bundle* b, uint32_t s) { return message(b->finishStream(s)); }
PW_EXPORT const uint8_t* pw_bundle_drop_stream(Bundle* b, uint32_t s) { return message(b->dropStream(s)); }
PW_EXPORT double pw_bundle_stream_bytes_received(Bundle* b, uint32_t s) { return b->streamBytesReceived(s); }
PW_EXPORT int pw_bundle_stream_finished(Bundle* b, uint32_t s) { return b->streamFinished(s); }
PW_EXPORT const uint8_t* pw_bundle_decode(Bundle* b, int depth) { return message(b->decode(depth)); }
PW_EXPORT const uint8_t* pw_bundle_decode_patches(Bundle* b, int depth) { return message(b->decodePatches(depth)); }
PW_EXPORT const uint8_t* pw_bundle_patch_detail_depths(Bundle* b) {
  return answer([&](Values& out) { return b->patchDetailDepths(out); });
}
PW_EXPORT const uint8_t* pw_bundle_vertex_parents(Bundle* b) {
  return answer([&](Values& out) { return b->vertexParents(out); });
}
PW_EXPORT int pw_bundle_depth(Bundle* b) { return b->depth(); }
PW_EXPORT uint32_t pw_bundle_vertex_count(Bundle* b, int level) { return b->vertexCount(level); }
PW_EXPORT uint32_t pw_bundle_face_count(Bundle* b, int level) { return b->faceCount(level); }
PW_EXPORT uint32_t pw_bundle_mesh_vertex_count(Bundle* b) { return b->meshVertexCount(); }
PW_EXPORT uint32_t pw_bundle_mesh_face_count(Bundle* b) { return b->meshFaceCount(); }
PW_EXPORT const uint8_t* pw_bundle_surface(Bundle* b) {
  return answer([&](Values& out) { return b->surface(out), std::string(); });
}

// A hierarchy over faces in input 0 (its error() says why it failed).
PW_EXPORT HierarchyHandle* pw_hierarchy_new(uint32_t baseVertexCount, int levels) {
  HierarchyHandle* h = new HierarchyHandle(baseVertexCount, levels);
  releaseInput();
  return h;
}
PW_EXPORT void pw_hierarchy_delete(HierarchyHandle* h) { delete h; }
PW_EXPORT const uint8_t* pw_hierarchy_error(HierarchyHandle* h) { return message(h->error()); }
PW_EXPORT int pw_hierarchy_levels(HierarchyHandle* h) { return h->levels(); }
PW_EXPORT uint32_t pw_hierarchy_vertex_count(HierarchyHandle* h, int j) { return h->vertexCount(j); }
PW_EXPORT uint32_t pw_hierarchy_face_count(HierarchyHandle* h, int j) { return h->faceCount(j); }
PW_EXPORT uint32_t pw_hierarchy_edge_count(HierarchyHandle* h, int j) { return h->edgeCount(j); }
PW_EXPORT const uint8_t* pw_hierarchy_faces(HierarchyHandle* h, int j) {
  return answer([&](Values& out) { return h->faces(out, j); });
}
PW_EXPORT const uint8_t* pw_hierarchy_edges(HierarchyHandle* h, int j) {
  return answer([&](Values& out) { return h->edges(out, j); });
}
