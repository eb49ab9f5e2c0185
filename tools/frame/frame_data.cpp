// Prints the data blocks of demo/modes2.ax and demo/reduce1.ax: a free 3D-beam
// grillage of 5 by 2 nodes (structures::gridFrame, 60 freedoms, consistent mass),
// as Matrix Market blocks nodes,set=1 (node x y z), freedoms,set=1 (node
// component), connectivity,set=1 (beam lines for amv), and the lower triangles of K and M (coordinate, symmetric), every
// value to 17 significant digits. ctest checks that the decks hold exactly this.
#include <cstdio>
#include <vector>

#include "flaps/structures/frame.h"

namespace fs = flaps::structures;

namespace {

void sparseBlock(const char* block, const char* mid, const fs::SpMat& A) {
  long nnz = 0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (fs::SpMat::InnerIterator it(A, k); it; ++it)
      if (it.row() >= it.col()) ++nnz;
  std::printf("%s {{\n%%%%MatrixMarket matrix coordinate real symmetric\n%% mid: %s\n%ld %ld %ld\n", block, mid,
              long(A.rows()), long(A.cols()), nnz);
  for (int k = 0; k < A.outerSize(); ++k)
    for (fs::SpMat::InnerIterator it(A, k); it; ++it)
      if (it.row() >= it.col()) std::printf("%ld %ld %.17g\n", long(it.row() + 1), long(it.col() + 1), it.value());
  std::printf("}}\n");
}

}  // namespace

int main() {
  const auto f = fs::gridFrame(5, 2, 20.0, 12.0, fs::BeamSection{}, 0.4, false);
  std::printf("frame_nodes {{\n%%%%MatrixMarket matrix array real general\n%% mid: nodes,set=1\n%zu 4\n", f.nodes.nodes.size());
  for (int c = 0; c < 4; ++c)
    for (const auto& p : f.nodes.nodes) std::printf("%.17g\n", c == 0 ? double(p.number) : c == 1 ? p.x : c == 2 ? p.y : p.z);
  std::printf("}}\n");
  std::printf("frame_freedoms {{\n%%%%MatrixMarket matrix array real general\n%% mid: freedoms,set=1\n%zu 2\n",
              f.freedoms.freedoms.size());
  for (const auto& x : f.freedoms.freedoms) std::printf("%ld\n", long(x.node));
  for (const auto& x : f.freedoms.freedoms) std::printf("%d\n", x.dof);
  std::printf("}}\n");
  // Connectivity for amv: the beams along the span, then across (0 lifts the pen).
  std::vector<long> conn;
  for (int j = 1; j <= 2; ++j) {
    for (int i = 1; i <= 5; ++i) conn.push_back(1000L * i + j);
    conn.push_back(0);
  }
  for (int i = 1; i <= 5; ++i) {
    conn.push_back(1000L * i + 1);
    conn.push_back(1000L * i + 2);
    conn.push_back(0);
  }
  std::printf("frame_conn {{\n%%%%MatrixMarket matrix array real general\n%% mid: connectivity,set=1\n%zu 1\n", conn.size());
  for (long c : conn) std::printf("%ld\n", c);
  std::printf("}}\n");
  sparseBlock("frame_stif", "K", f.K);
  sparseBlock("frame_mass", "M", f.M);
  return 0;
}
