// The remeshing that `patchwave encode` applies to irregular input and `info` reports from
// a bundle, beside `patchwave remesh` itself (registered through commands.h).
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "patchwave/bundle.h"
#include "patchwave/encode.h"
#include "patchwave/remesh.h"
#include "patchwave/semi_regular.h"
#include "patchwave/status.h"

namespace patchwave::tools {

// Adds --levels/--base-faces/--max-vertices/--vertex-ratio (the sizing of remesh.h) to a
// subcommand; an empty `levelsName` leaves --levels to the caller (encode's own).
void addRemeshSizeOptions(CLI::App* app, RemeshOptions* options, const std::string& levelsName = "--levels");

// For encode: remeshes `mesh` (read from `path`), prints the report, and records the
// remeshing error and the input's size in `source`.
StatusOr<SemiRegularMesh> remeshForEncode(const TriMesh& mesh, const std::string& path, const RemeshOptions& options,
                                          EncodeSource* source);

// `info` of a bundle: its 'RMSH' section as JSON, and as text from that JSON.
nlohmann::json remeshRecordJson(const BundleIndex& index);
void printRemeshRecord(const nlohmann::json& j);

}  // namespace patchwave::tools
