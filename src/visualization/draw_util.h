// Private helpers shared by the cairo drawings (plots, matrix images).
#pragma once

#include <cairo.h>

#include <functional>
#include <string>

#include "flaps/visualization/plot.h"

namespace flaps::visualization::detail {

inline constexpr const char* kFontFamily = "DejaVu Sans";

// Text extents without a target surface (a 1x1 scratch image).
class TextMeasure {
 public:
  TextMeasure();
  ~TextMeasure();
  TextMeasure(const TextMeasure&) = delete;
  TextMeasure& operator=(const TextMeasure&) = delete;
  double width(const std::string& s, double size);

 private:
  cairo_surface_t* surf_;
  cairo_t* cr_;
};

// Draws s with its anchor at (x, y): ax = 0 left, 0.5 centre, 1 right;
// ay = 0 top, 0.5 middle, 1 baseline-ish bottom. Uses the current font size.
void showText(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay);

// Creates the surface for ext (png, svg, pdf; "" = png), calls draw, writes path.
void renderWith(const std::string& ext, const std::string& path, int width, int height,
                const std::function<void(cairo_t*)>& draw);

void drawPlot(cairo_t* cr, const Plot& plot, const Frame& f);

}  // namespace flaps::visualization::detail
