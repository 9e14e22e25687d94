// What the subcommands share: the one error path (Failure, caught in main) and the
// options more than one subcommand takes.
#pragma once

#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "patchwave/segment.h"
#include "patchwave/status.h"
#include "patchwave/wavelet.h"

namespace patchwave::tools {

// Every failure of a subcommand: main prints "patchwave: error: <message>" and exits 1.
struct Failure {
  std::string message;
};

// Throws a Failure if `status` is an error: its message, prefixed by `context` (e.g. the
// file name) if there is one.
void orFail(const Status& status, const std::string& context = "");
// The value, or that Failure.
template <class T>
T orFail(StatusOr<T> result, const std::string& context = "") {
  if (!result.ok()) orFail(result.status(), context);
  return std::move(result).value();
}

// --levels: at most this many subdivision levels of a semi-regular input (encode, segment).
void addMaxLevelsOption(CLI::App* command, int* maxLevels);

// --min-patch-faces and --max-patch-faces (encode, segment).
void addPatchSizeOptions(CLI::App* command, PatchSizes* sizes);

// The filter a --filter butterfly|linear names (CLI11 has checked the name).
WaveletFilter filterOf(const std::string& name);

// A --json report on stdout.
void printJson(const nlohmann::json& j);

}  // namespace patchwave::tools
