#pragma once
// Progress of long tool runs on stderr (never stdout: stdout carries the `key: value` figures).
// On a terminal: one line redrawn in place; in a log (the demo, CI): a line every 10 %.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

namespace vegetation_nav {
namespace tools {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label = "") : label_(std::move(label)), tty_(::isatty(2)) {}

  /// `done` of `total` (any unit); `extra` is printed after the percentage.
  void update(double done, double total, const std::string& extra = "") {
    if (!(total > 0)) return;
    const double f = std::min(1.0, std::max(0.0, done / total));
    const auto now = std::chrono::steady_clock::now();
    if (tty_) {
      if (now - last_ < std::chrono::milliseconds(250) && f < 1.0) return;
      last_ = now;
      const int width = 30, fill = static_cast<int>(width * f);
      std::fprintf(stderr, "\r%s[%s%s] %5.1f%% %s", prefix().c_str(),
                   std::string(std::size_t(fill), '#').c_str(),
                   std::string(std::size_t(width - fill), '.').c_str(), 100.0 * f, extra.c_str());
    } else {
      const int decile = static_cast<int>(10.0 * f);
      if (decile <= last_decile_) return;
      last_decile_ = decile;
      std::fprintf(stderr, "%s%3d%% %s\n", prefix().c_str(), 10 * decile, extra.c_str());
    }
    std::fflush(stderr);
    shown_ = true;
  }
  /// Ends the line on a terminal.
  void done() {
    if (tty_ && shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  std::string prefix() const { return label_.empty() ? "" : label_ + ": "; }
  std::string label_;
  bool tty_;
  bool shown_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace tools
}  // namespace vegetation_nav
