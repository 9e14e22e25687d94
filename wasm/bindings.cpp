// JavaScript bindings of the decoder side (embind). Failures are returned as messages,
// never thrown across the boundary: index.mjs turns them into JavaScript errors.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <string>
#include <vector>

#include "patchwave/hierarchy.h"

namespace pw = patchwave;
using emscripten::val;

namespace {

// Copies a JavaScript typed array into a vector with one memcpy.
template <class T>
std::vector<T> fromTypedArray(const val& array) {
  std::vector<T> out(array["length"].as<size_t>());
  val view(emscripten::typed_memory_view(out.size(), out.data()));
  view.call<void>("set", array);
  return out;
}

class HierarchyHandle {
 public:
  HierarchyHandle(uint32_t baseVertexCount, const val& faces, int levels) {
    const std::vector<uint32_t> flat = fromTypedArray<uint32_t>(faces);
    if (flat.size() % 3 != 0) {
      error_ = "face index array length " + std::to_string(flat.size()) + " is not a multiple of 3";
      return;
    }
    std::vector<pw::Triangle> triangles(flat.size() / 3);
    for (size_t i = 0; i < triangles.size(); ++i)
      triangles[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
    auto built = pw::Hierarchy::build(baseVertexCount, triangles, levels);
    if (built.ok()) hierarchy_ = std::move(built).value();
    else error_ = built.status().message();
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
