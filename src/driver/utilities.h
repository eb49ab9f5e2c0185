// apex keywords about the program itself (manual 10.6.2): `help [command]`, `-v`/`-r` (which
// release), `spy` (this user's running jobs) and `kill N`.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace flaps::driver {

// The folder of the reference pages: $AXROOT/docs, else the source tree's docs/.
std::string docsDirectory();

// `help` alone: where the documentation is and the pages it has. `help NAME`: the reference page
// of a command (docs/NAME.md) or of a format (docs/formats/NAME.md), printed to `out`.
// Returns 0, or 1 with a message naming the close pages when NAME has none.
int printHelpPage(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The release line printed by `apex -v` and `apex -r`.
std::string releaseString();
// `-v VERSION` / `-rN` before a deck: 0 when they name this release (the only one installed),
// else 1 after a message. `value` is empty for a bare `-v` or `-r`.
int checkRelease(const std::string& option, const std::string& value, std::ostream& err);

// A running apex job of this user: its process id (the job number) and its AxTmp directory.
struct RunningJob {
  int pid = 0;
  std::string tmpDir, cwd, command, state;
  double elapsedSeconds = 0;
  std::vector<int> children;  // processes the job started (shell lines, viewers)
};
std::vector<RunningJob> runningJobs();

int spyMain(std::ostream& out);
int killMain(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace flaps::driver
