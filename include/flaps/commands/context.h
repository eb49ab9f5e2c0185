// What a running command can reach: the job's database, its parameter table,
// its output streams and settings, and its private temporary directory.
#pragma once

#include <iostream>
#include <memory>
#include <string>

#include "flaps/database/database.h"

namespace flaps::parameters {
class ParameterTable;
}

namespace flaps::commands {

struct OutputSettings {
  int pageWidth = 130;  // output{pagewidth=}; PAGEWIDTH
  int timer = 1;        // output{timer=}: timing tables on stderr (0 = none)
};

struct Context {
  db::Database database;
  // The job's parameter table (manual chapter 5), shared by every command and
  // saved with savefiles. Created by the driver.
  std::shared_ptr<parameters::ParameterTable> parameters;
  OutputSettings output;
  std::ostream* out = &std::cout;  // output{out=} redirects
  std::ostream* err = &std::cerr;  // output{err=} redirects
  // Owners of the files out/err point to after output{out=,err=}.
  std::shared_ptr<std::ostream> outFile, errFile;
  std::string tmpDir;              // $axtmp: the job's AxTmp<pid> with its data blocks
  bool interactive = false;
  bool stderrIsTerminal = false;   // progress displays only when true

  // A file name as the user wrote it: a data block of that name in tmpDir
  // when one exists, otherwise the name itself.
  std::string resolveFile(const std::string& name) const;
};

}  // namespace flaps::commands
