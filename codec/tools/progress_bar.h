// The progress display of long subcommands (remesh, encode): on a terminal, one line on
// stderr per stage, its bar redrawn in place at most ten times a second and ended with
// a newline and the stage's time when the stage ends ("levels (2)" for the second time a
// stage comes: the remesher's sizing tries); when stderr is not a terminal, nothing at
// all (pipes and tests see the output as without it).
#pragma once

#include <chrono>
#include <map>
#include <string>

#include "patchwave/progress.h"

namespace patchwave::tools {

class ProgressBar {
 public:
  ProgressBar();  // on when stderr is a terminal
  explicit ProgressBar(bool on);
  ~ProgressBar();  // ends a line left open (a failure unwinding past it)
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // For RemeshOptions/EncodeOptions::progress: empty when off. Valid while this lives.
  ProgressSink sink();

 private:
  void update(Stage stage, double fraction);
  void draw(double fraction, bool last);

  bool on_;
  bool open_ = false;  // a stage's line is on the screen, not ended yet
  Stage stage_ = Stage::kClean;
  std::string label_;          // its name, and which time it comes if not the first
  std::map<Stage, int> seen_;  // how often each stage has started
  double fraction_ = 0;
  std::chrono::steady_clock::time_point start_, drawn_;
};

}  // namespace patchwave::tools
