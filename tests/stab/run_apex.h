// Runs the built apex on a deck inside a scratch directory, for end-to-end
// tests of commands that write files (plots, savefiles, ESA files).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace flaps::testing {

struct ApexRun {
  int status = -1;     // std::system's status: 0 when apex exited 0
  std::string output;  // stdout and stderr together
};

// A fresh directory under the system temporary directory, removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag)
      : path_(std::filesystem::temp_directory_path() / ("flaps_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Writes `deck` as deck.ax in `dir` and runs apex there.
inline ApexRun runApex(const std::filesystem::path& dir, const std::string& deck) {
  std::ofstream(dir / "deck.ax") << deck;
  std::string cmd = "cd '" + dir.string() + "' && '" + FLAPS_APEX + "' deck.ax > out.txt 2>&1";
  ApexRun r;
  r.status = std::system(cmd.c_str());
  std::ifstream in(dir / "out.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

}  // namespace flaps::testing
