#pragma once
// Progress output shared by the long-running subcommands: a bar on a terminal, one line per step
// in a log, every 5 % and at the end.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>

namespace digfleet::app {

class ProgressPrinter {
 public:
  ProgressPrinter(std::string what, bool quiet)
      : what_(std::move(what)), quiet_(quiet), terminal_(isatty(fileno(stderr)) != 0) {}
  void operator()(int done, int total) const {
    if (quiet_ || !(done == total || done % std::max(1, total / 20) == 0)) return;
    std::cerr << (terminal_ ? "\r" : "") << what_ << ": " << done << "/" << total << " clips"
              << (terminal_ ? "" : "\n") << std::flush;
    if (terminal_ && done == total) std::cerr << '\n';
  }

 private:
  std::string what_;
  bool quiet_;
  bool terminal_;
};

}  // namespace digfleet::app
