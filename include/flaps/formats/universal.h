// Universal files (SDRC/I-DEAS "UFF"/"UNV"; manual 1.1.1 and 10.12 "universal";
// algorithms.md "Universal files"; decisions.md on sets).
//
// A file is a sequence of datasets, each between lines holding `-1` in columns 5-6, the first
// line inside giving the dataset number. Read here:
//   15    nodes: label, definition and displacement coordinate systems, colour, x y z
//   2411  nodes in double precision (two records per node)
//   2412  elements, turned into outline polylines (beams as lines, faces as closed loops,
//         linear tetrahedra/wedges/bricks as their edges, others through their nodes in order)
//   82    trace lines: node lists where 0 lifts the pen
//   55    data at nodes: one dataset per mode; real or complex, 1, 3 or 6 values per node;
//         normal modes give the frequency (Hz), complex modes the eigenvalue
//   164   units: factors f such that SI value = file value / f (length, force, temperature)
// Other datasets are skipped. Units are applied: lengths (coordinates and the translations of
// mode shapes; rotations have no length) are converted to `targetLengthPerMeter` (default
// inches, the project's internal unit) when the file has a dataset 164.
//
// The nodal set maps to matrices as decisions.md asks, see nodalSetMatrices().
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "flaps/formats/matrix.h"

namespace flaps::formats {

struct Node {
  int64_t id = 0;
  double x = 0, y = 0, z = 0;
  int defCs = 0, dispCs = 0, color = 0;
};

struct Units {
  bool present = false;
  int code = 0;
  std::string description;
  double length = 1, force = 1, temperature = 1, temperatureOffset = 0;  // file units per SI
};

struct NodalSet {
  std::vector<Node> nodes;
  std::vector<Freedom> freedoms;          // rows of `modes`: (node, dof 1-6, or 0 for scalars)
  MatrixData modes = RealDense();         // dense, freedoms x modes, real or complex
  std::vector<double> frequencies;        // Hz, one per mode
  std::vector<std::complex<double>> eigenvalues;  // complex modes only (rad/s), else empty
  std::vector<int64_t> modeNumbers;       // as given in the file (record 7)
  std::vector<int64_t> connectivity;      // node ids, 0 = pen up
  Units units;                            // as read from dataset 164 (before conversion)
  double lengthScale = 1;                 // factor applied to lengths on reading
};

struct UniversalReadOptions {
  bool applyUnits = true;
  double targetLengthPerMeter = 1.0 / 0.0254;  // inches
};

NodalSet readUniversal(const std::string& path, const UniversalReadOptions& opt = {});
NodalSet readUniversalText(std::string_view text, const std::string& fileName,
                           const UniversalReadOptions& opt = {});
bool looksLikeUniversal(std::string_view text);

// `nodes,set=N` (n x 5: id x y z defCs), `freedoms,set=N` (m x 2: node dof), `modes,set=N`,
// `freqs,set=N` (Hz, a column) and `connectivity,set=N` (a column); empty parts are omitted.
std::vector<NamedMatrix> nodalSetMatrices(const NodalSet& set, int setNumber = 1);

struct UniversalWriteOptions {
  bool fullPrecision = false;  // E25.16 fields (bit-exact) instead of the standard E13.5
  std::string title = "Flaps";
};

// Datasets 15 (nodes), 82 (connectivity, split in trace lines of at most 250 nodes) and one 55
// per mode (3 values per node, or 6 when any freedom is a rotation; complex when the modes are).
std::string writeUniversalText(const NodalSet& set, const UniversalWriteOptions& opt = {});
void writeUniversal(const std::string& path, const NodalSet& set, const UniversalWriteOptions& opt = {});

}  // namespace flaps::formats
