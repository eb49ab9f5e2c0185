// Matrix images (print{..., matview} and apex matview, 8.2, 10.16, figure 8.1).
//
// Every element is a cell coloured by its value; a colour bar beside the
// matrix gives the scale. Exact zeros stay white so the sparsity structure
// shows. Signed data use a diverging map (blue negative, red positive) over
// the symmetric range [-max|a|, max|a|]; with `absolute` (or data without
// negative values) a sequential map from pale yellow to dark purple over
// [0, max|a|] (or [min, max] for positive data when not absolute). gamma
// plays the part of MatView's colour-map slider: the colour of a value is
// taken at t^gamma of its normalised magnitude t, so gamma < 1 makes small
// elements visible next to large ones.
//
// Matrices larger than the image are reduced block-wise, keeping in each block
// the element of largest magnitude (so no nonzero disappears). Complex
// matrices are shown by magnitude.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "flaps/visualization/plot.h"

namespace flaps::visualization {

struct MatviewOptions {
  std::string title;        // e.g. the matrix id
  bool absolute = false;    // show |a|
  double gamma = 1.0;       // colour-map distortion, > 0
  std::optional<double> vmin, vmax;  // colour range (both or neither)
  int maxSize = 800;        // the matrix part of the image is at most this many pixels
};

// Where things were drawn (device units), for callers that annotate and for tests.
struct MatviewLayout {
  double left = 0, top = 0;  // upper-left corner of cell (0,0)
  double cell = 1;           // cell size
  int rows = 0, cols = 0;    // cells drawn (after block reduction)
  int blockRows = 1, blockCols = 1;  // matrix rows/columns per cell
  double lo = 0, hi = 1;     // colour range
  bool diverging = false;
  double barLeft = 0, barTop = 0, barWidth = 0, barHeight = 0;
  int width = 0, height = 0;  // the whole image
};

// Colour of a value with the range and map of a layout (white for exact zero).
Rgb matviewColor(double v, const MatviewLayout& l, double gamma = 1.0);

// Writes the image, format by extension (.png, .svg, .pdf, .html; none = PNG).
// Throws flaps::Error for an empty matrix or bad options.
MatviewLayout renderMatview(const Eigen::MatrixXd& a, const std::string& path,
                            const MatviewOptions& opt = {});
MatviewLayout renderMatview(const Eigen::MatrixXcd& a, const std::string& path,
                            const MatviewOptions& opt = {});

}  // namespace flaps::visualization
