// app/commands/cmd_decode.cpp — `headcount decode` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_decode(int, char**) {
  std::fprintf(stderr, "headcount decode: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
