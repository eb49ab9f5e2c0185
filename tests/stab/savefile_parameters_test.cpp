// The job's parameter table travels with savefiles (manual chapter 5, issue 3
// item 1): a parameter defined in one job is there after restore in another.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {
std::string run(const fs::path& dir, const std::string& deck, int& status) {
  std::ofstream(dir / "deck.ax") << deck;
  std::string cmd = "cd '" + dir.string() + "' && '" + FLAPS_APEX + "' deck.ax > out.txt 2>&1";
  status = std::system(cmd.c_str());
  std::ifstream in(dir / "out.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(SavefileParameters, DefinitionsSurviveSaveAndRestore) {
  fs::path dir = fs::temp_directory_path() / ("flaps_savepar_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  int status = 0;
  std::string first = run(dir,
                          "alge { a = I{size=2} }\n"
                          "param { i=a, o=b, fuel(Fuel Load)[0:100] = 25 }\n"
                          "save { o=job.sf }\nend\n",
                          status);
  ASSERT_EQ(status, 0) << first;
  EXPECT_NE(first.find("saved 2 matrices and the parameter table on job.sf"), std::string::npos) << first;
  std::string second = run(dir, "restore { job.sf }\nprint { parameters }\nend\n", status);
  ASSERT_EQ(status, 0) << second;
  EXPECT_NE(second.find("restored the parameter table from job.sf"), std::string::npos) << second;
  EXPECT_NE(second.find("fuel(Fuel Load)[0:100] = 25"), std::string::npos) << second;
  fs::remove_all(dir);
}
