// The subcommands of the tool, one file each (<name>_command.cpp). Each registers its
// options on the tool and returns what runs it; main runs the one the command line names.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace patchwave::tools {

// A registered subcommand: its node in the command line (true once parsed if named) and
// its body, which throws Failure (command_util.h) on any error.
struct Command {
  CLI::App* app = nullptr;
  std::function<void()> run;
};

Command addInfoCommand(CLI::App& app);       // a mesh's or a bundle's statistics
Command addMetricCommand(CLI::App& app);     // surface distance of two meshes
Command addSubdivideCommand(CLI::App& app);  // midpoint 1-to-4 splits
Command addConvertCommand(CLI::App& app);    // between mesh formats
Command addNoiseCommand(CLI::App& app);      // displacement along the normals
Command addEncodeCommand(CLI::App& app);     // a mesh into a bundle
Command addRemeshCommand(CLI::App& app);     // any manifold mesh to a semi-regular one
Command addSegmentCommand(CLI::App& app);    // patches by wavelet roughness, as colours
Command addDecodeCommand(CLI::App& app);     // a bundle, whole, cut or selective, to a mesh

}  // namespace patchwave::tools
