// app/commands/cmd_eval.cpp — `headcount eval` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_eval(int, char**) {
  std::fprintf(stderr, "headcount eval: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
