// vis and print{matview} in a deck write files instead of windows
// (decisions.md): the HTML page of a stab solution carries both modes and the
// flutter target; the matrix image is a PNG.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flaps/formats/esa.h"
#include "run_apex.h"

namespace fs = std::filesystem;

TEST(VisDeck, SolutionPlotAndMatrixImage) {
  const fs::path deckPath = fs::path(FLAPS_TEST_DIR) / ".." / ".." / "demo" / "typsec.ax";
  std::ifstream src(deckPath);
  ASSERT_TRUE(src) << deckPath;
  std::stringstream ss;
  ss << src.rdbuf();
  std::string deck = ss.str();
  // Insert the plots before the deck's own checks.
  const std::string marker = "vector<Real> v = targetValues";
  auto at = deck.find(marker);
  ASSERT_NE(at, std::string::npos);
  deck.insert(at, "vis { id=pk, x=vtas, y=growth, o=pk.html, ymin=-1, ymax=1 }\nvis { id=pk, x=vtas, y=(freq, log), o=pk.png }\n"
                  "print { stif, matview, o=stif.png }\nexport { id=pk, vtas, freq, growth }\n"
                  "import { pk.esa, id=again, runid=mode_2 }\n"
                  "if (!checkTarget(\"again\", \"growth\", \"vtas\", targetValues(\"pk\", \"growth\", \"vtas\"), 12)) exit(5);\n"
                  "vis { id=again, x=vtas, y=freq, o=again.svg }\n");
  flaps::testing::ScratchDir scratch("vis");
  const fs::path& dir = scratch.path();
  auto run = flaps::testing::runApex(dir, deck);
  ASSERT_EQ(run.status, 0) << run.output;
  std::ifstream html(dir / "pk.html");
  std::stringstream page;
  page << html.rdbuf();
  EXPECT_NE(page.str().find("mode 1"), std::string::npos);
  EXPECT_NE(page.str().find("mode 2"), std::string::npos);
  EXPECT_NE(page.str().find("Growth Rate"), std::string::npos);
  for (const char* png : {"pk.png", "stif.png"}) {
    std::ifstream f(dir / png, std::ios::binary);
    char sig[8] = {};
    f.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG") << png;
  }
  // export{id=pk, vtas, freq, growth} (10.8.3) wrote pk.esa with those columns.
  auto curves = flaps::formats::readEsa((dir / "pk.esa").string());
  ASSERT_EQ(curves.size(), 2u);
  ASSERT_EQ(curves[1].params.size(), 3u);
  EXPECT_EQ(curves[1].params[2].name, "growth");
  int targets = 0;
  for (bool t : curves[1].target) targets += t;
  EXPECT_EQ(targets, 1);
}
