// app/commands/commands.hpp — the subcommands of the one headcount binary.
#pragma once

namespace hc::app {

struct Command {
  const char* name;
  int (*main)(int argc, char** argv);  // argv[0] is the subcommand name
  const char* summary;
};

int cmd_run(int argc, char** argv);        // cmd_run.cpp
int cmd_sim(int argc, char** argv);        // cmd_sim.cpp
int cmd_replay(int argc, char** argv);     // cmd_replay.cpp
int cmd_disparity(int argc, char** argv);  // cmd_disparity.cpp
int cmd_segment(int argc, char** argv);    // cmd_segment.cpp
int cmd_eval(int argc, char** argv);       // cmd_eval.cpp
int cmd_record(int argc, char** argv);     // cmd_record.cpp
int cmd_decode(int argc, char** argv);     // cmd_decode.cpp
int cmd_keys(int argc, char** argv);       // cmd_keys.cpp

inline constexpr Command kCommands[] = {
    {"run", cmd_run, "run the appliance on a board: camera -> counts -> Modbus/GPIO/console"},
    {"sim", cmd_sim, "render a simulator scenario to a replay directory with ground truth"},
    {"replay", cmd_replay, "run the whole pipeline on a replay directory; write tracks and counts"},
    {"disparity", cmd_disparity, "stereo-match one image pair (full-frame, or restricted to masks)"},
    {"segment", cmd_segment, "background/shadow segmentation of an image sequence (CDnet labels)"},
    {"eval", cmd_eval, "score a replay against its ground truth"},
    {"record", cmd_record, "record frames from a board's camera into the replay format"},
    {"decode", cmd_decode, "turn a raw camera capture dump into the replay format"},
    {"keys", cmd_keys, "list every configuration key (docs/config.md is generated from it)"},
};

}  // namespace hc::app
