// app/main.cpp — the headcount binary: dispatches to a subcommand.
#include <cstdio>
#include <cstring>

#include "commands/commands.hpp"
#include "version.hpp"

namespace {

void print_usage() {
  std::printf("headcount %s — stereo people counter firmware\n\nusage: headcount COMMAND [options]\n\ncommands:\n",
              hc::kVersionString);
  for (const auto& c : hc::app::kCommands) std::printf("  %-10s %s\n", c.name, c.summary);
  std::printf("\n'headcount COMMAND --help' describes each command. 'headcount --version' prints the version.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    print_usage();
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("headcount %s\n", hc::kVersionString);
    return 0;
  }
  for (const auto& c : hc::app::kCommands) {
    if (!std::strcmp(argv[1], c.name)) return c.main(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "headcount: unknown command '%s' (see headcount --help)\n", argv[1]);
  return 2;
}
