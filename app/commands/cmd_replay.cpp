// app/commands/cmd_replay.cpp — `headcount replay` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_replay(int, char**) {
  std::fprintf(stderr, "headcount replay: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
