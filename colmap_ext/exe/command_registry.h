// The one table of our subcommands. Everything not in it goes to the real COLMAP.
#pragma once

#include <string>
#include <vector>

namespace salientgs {

struct Command {
  std::string name;
  int (*run)(int argc, char** argv);  // argv[0] is the command name
  std::string summary;
};

const std::vector<Command>& OurCommands();
// nullptr when `name` is not ours.
const Command* FindCommand(const std::string& name);

// Runs our command, turning salientgs::Error (and any other exception) into
// "ERROR: ..." on stderr and exit code 1.
int RunCommand(const Command& command, int argc, char** argv);

// `colmap help`: our commands, then the real COLMAP's list.
int PrintHelp(const std::string& program_name);

// Replaces this process with the real COLMAP, argv untouched; on failure to
// find or start it prints why and returns 1.
int ForwardToColmap(int argc, char** argv);

}  // namespace salientgs
