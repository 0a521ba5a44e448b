// app/commands/cmd_run.cpp — `headcount run --board DIR [--config FILE] [--set key=value ...]`: the appliance.
#include <csignal>
#include <cstdio>

#include "appliance.hpp"
#include "cli.hpp"
#include "commands/commands.hpp"
#include "signals.hpp"

namespace hc::app {

static const char kRunHelp[] =
    "usage: headcount run --board DIR [--config FILE] [--set key=value ...]\n"
    "\n"
    "Runs the appliance: reads the board's camera, counts people, serves the building interfaces and\n"
    "prints a one-line live status on stderr until Ctrl-C or SIGTERM.\n"
    "\n"
    "  --board DIR      board folder holding board.conf (e.g. board/host-sim)\n"
    "  --config FILE    site configuration laid over board.conf\n"
    "  --set key=value  override one key (repeatable); keys are listed in docs/config.md\n"
    "\n"
    "Exit status: 0 after a clean stop, 1 when the appliance could not start, 2 on a usage error.\n";

int cmd_run(int argc, char** argv) {
  Args args(argc, argv, 1, {{"--board", true, false}, {"--config", true, false}, {"--set", true, true}});
  if (args.help()) {
    std::fputs(kRunHelp, stdout);
    return 0;
  }
  if (!args.ok()) return usage_error("run", args.error());
  if (!args.positional().empty()) return usage_error("run", "unexpected argument '" + args.positional()[0] + "'");
  if (!args.has("--board")) return usage_error("run", "--board DIR is required (e.g. --board board/host-sim)");

  for (;;) {
    Config cfg;
    std::string err;
    if (!load_layered_config(args.get("--board"), args.get("--config"), args.all("--set"), cfg, err)) {
      std::fprintf(stderr, "headcount run: configuration error: %s\nheadcount run: refusing to start\n", err.c_str());
      return 1;
    }
    install_stop_signals();
    Appliance app;
    if (!app.init(cfg, err)) {
      std::fprintf(stderr, "headcount run: cannot start: %s\n", err.c_str());
      return 1;
    }
    app.run(stop_requested());
    const bool restart = app.restart_requested() && !stop_requested().load();
    app.shutdown();
    if (!restart) break;
    std::fprintf(stderr, "headcount run: restarting\n");
  }
  std::fprintf(stderr, "headcount run: stopped\n");
  return 0;
}

}  // namespace hc::app
