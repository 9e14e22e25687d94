#include "progress_bar.h"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace patchwave::tools {

namespace {

constexpr int kBarWidth = 30;
constexpr auto kRedraw = std::chrono::milliseconds(100);  // at most ten times a second

double secondsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

ProgressBar::ProgressBar() : ProgressBar(::isatty(::fileno(stderr)) == 1) {}

ProgressBar::ProgressBar(bool on) : on_(on) {}

ProgressBar::~ProgressBar() {
  if (open_) draw(fraction_, true);
}

ProgressSink ProgressBar::sink() {
  if (!on_) return {};
  return [this](Stage stage, double fraction) { update(stage, fraction); };
}

void ProgressBar::update(Stage stage, double fraction) {
  const auto now = std::chrono::steady_clock::now();
  if (open_ && stage != stage_) draw(fraction_, true);  // a stage that never said it ended
  if (!open_) {
    open_ = true;
    stage_ = stage;
    const int count = ++seen_[stage];
    label_ = std::string(stageName(stage)) + (count > 1 ? " (" + std::to_string(count) + ")" : "");
    start_ = now;
    drawn_ = now - kRedraw;
  }
  fraction_ = fraction;
  if (fraction >= 1.0) return draw(1.0, true);
  if (now - drawn_ >= kRedraw) draw(fraction, false);
}

void ProgressBar::draw(double fraction, bool last) {
  const auto now = std::chrono::steady_clock::now();
  drawn_ = now;
  const int filled = int(fraction * kBarWidth + 0.5);
  const std::string bar = std::string(size_t(filled), '#') + std::string(size_t(kBarWidth - filled), '.');
  std::fprintf(stderr, "\r  %-13s [%s] %3d%% %6.1f s", label_.c_str(), bar.c_str(), int(fraction * 100 + 0.5),
               secondsBetween(start_, now));
  if (last) {
    std::fputc('\n', stderr);
    open_ = false;
  }
  std::fflush(stderr);
}

}  // namespace patchwave::tools
