// app/commands/cmd_disparity.cpp — `headcount disparity` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_disparity(int, char**) {
  std::fprintf(stderr, "headcount disparity: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
