// RGBA raster images: PNG input/output (libpng) and an animated-GIF encoder.
//
// Our machines have no display (decisions.md, "Visualization without a
// display"), so off-screen renderings end up in files. The GIF encoder is our
// own (GIF89a, LZW with variable code width and the NETSCAPE2.0 loop
// extension); frames are reduced to one shared 256-colour palette: the
// 6x7x6 colour cube (252 entries) plus four greys, nearest entry per pixel.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flaps/core/error.h"

namespace flaps::visualization {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // row-major from the top row, 4 bytes per pixel

  Image() = default;
  Image(int w, int h, uint32_t fill = 0xffffffffu);  // fill is 0xRRGGBBAA
  uint8_t* at(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const uint8_t* at(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
};

// Throws flaps::Error on I/O failure or when the file is not a PNG.
void writePng(const Image& img, const std::string& path);
Image readPng(const std::string& path);

// The palette index the GIF encoder uses for a colour, and that entry's colour.
int gifPaletteIndex(uint8_t r, uint8_t g, uint8_t b);
void gifPaletteColor(int index, uint8_t rgb[3]);

// Writes an animated GIF that loops forever; every frame must have the size of
// the first. delayCs is the time per frame in hundredths of a second.
void writeAnimatedGif(const std::vector<Image>& frames, int delayCs, const std::string& path);

// Decodes a GIF written by writeAnimatedGif (or any non-interlaced GIF with a
// global palette and full-size frames) back to RGBA frames; for tests and
// checks, throws flaps::Error on anything else.
std::vector<Image> readGif(const std::string& path);

}  // namespace flaps::visualization
