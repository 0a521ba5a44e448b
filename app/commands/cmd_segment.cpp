// app/commands/cmd_segment.cpp — `headcount segment` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_segment(int, char**) {
  std::fprintf(stderr, "headcount segment: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
