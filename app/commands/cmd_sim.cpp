// app/commands/cmd_sim.cpp — `headcount sim` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_sim(int, char**) {
  std::fprintf(stderr, "headcount sim: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
