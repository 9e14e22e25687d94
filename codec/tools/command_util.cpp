#include "command_util.h"

#include <iostream>

namespace patchwave::tools {

void orFail(const Status& status, const std::string& context) {
  if (!status.ok()) throw Failure{context.empty() ? status.message() : context + ": " + status.message()};
}

void addMaxLevelsOption(CLI::App* command, int* maxLevels) {
  command->add_option("--levels", *maxLevels, "Use at most this many subdivision levels")
      ->check(CLI::Range(1, kMaxLevels));
}

void addPatchSizeOptions(CLI::App* command, PatchSizes* sizes) {
  command
      ->add_option(
          "--min-patch-faces", sizes->minFaces,
          "Merge patches of fewer base faces into a neighbour (-1: base faces / 64, and for encode at least 16384 "
          "finest faces a patch; 0: none)")
      ->check(CLI::Range(-1, 1 << 30));
  command
      ->add_option("--max-patch-faces", sizes->maxFaces,
                   "Cut patches of more base faces into compact pieces (0: none, default; -1: max(16, base faces / 8))")
      ->check(CLI::Range(-1, 1 << 30));
}

WaveletFilter filterOf(const std::string& name) {
  return name == "linear" ? WaveletFilter::kLinear : WaveletFilter::kButterfly;
}

void printJson(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

}  // namespace patchwave::tools
