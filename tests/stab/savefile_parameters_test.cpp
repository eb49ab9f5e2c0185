// The job's parameter table travels with savefiles (manual chapter 5, issue 3
// item 1): a parameter defined in one job is there after restore in another.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_apex.h"

namespace fs = std::filesystem;

TEST(SavefileParameters, DefinitionsSurviveSaveAndRestore) {
  flaps::testing::ScratchDir scratch("savepar");
  auto first = flaps::testing::runApex(scratch.path(),
                          "alge { a = I{size=2} }\n"
                          "param { i=a, o=b, fuel(Fuel Load)[0:100] = 25 }\n"
                          "save { o=job.sf }\nend\n");
  ASSERT_EQ(first.status, 0) << first.output;
  EXPECT_NE(first.output.find("saved 2 matrices and the parameter table on job.sf"), std::string::npos)
      << first.output;
  auto second = flaps::testing::runApex(scratch.path(), "restore { job.sf }\nprint { parameters }\nend\n");
  ASSERT_EQ(second.status, 0) << second.output;
  EXPECT_NE(second.output.find("restored the parameter table from job.sf"), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("fuel(Fuel Load)[0:100] = 25"), std::string::npos) << second.output;
}
