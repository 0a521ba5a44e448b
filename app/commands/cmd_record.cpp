// app/commands/cmd_record.cpp — `headcount record` (not yet built: its issue fills this file).
#include <cstdio>

#include "commands/commands.hpp"

namespace hc::app {

int cmd_record(int, char**) {
  std::fprintf(stderr, "headcount record: not part of this build yet\n");
  return 2;
}

}  // namespace hc::app
