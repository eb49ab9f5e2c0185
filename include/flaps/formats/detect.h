// Choosing the format of a file to import (manual 10.12.2 `format=`; decisions.md) and
// listing what a file holds (`apex catalog FILE`).
//
// The extension gives the first guess (.op4 OUTPUT4, .dmig/.pch/.bdf/.dat DMIG, .mat MAT-file,
// .mm/.mtx Matrix Market, .uf/.unv/.uff Universal, .esa ESA); the content decides when it
// clearly says otherwise (a MAT-file or HDF5 signature, a Matrix Market banner, a binary
// OUTPUT4 record frame, an OUTPUT4 header line, DMIG entries, Universal delimiters), so a
// misnamed file still reads. Proprietary sources (NASTRAN/BAP databases, Elfini, ATLAS) are
// recognised by name or extension and refused with a clear "not supported" error.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "flaps/formats/matrix.h"
#include "flaps/formats/universal.h"

namespace flaps::formats {

enum class Format {
  Unknown, Output4, Dmig, MatFile, MatrixMarket, Universal, Esa, Abcd,
  NastranDatabase, Elfini, Atlas
};

std::string formatName(Format f);                 // "output4", "dmig", "matlab", ...
// The `format=` option value (manual names and common aliases); Unknown when not recognised.
Format formatFromName(const std::string& name);
Format formatFromExtension(const std::string& path);
// From the first bytes of a file alone; Unknown when nothing matches.
Format formatFromContent(std::string_view head);
// The format of a file: the content when it is conclusive, else the extension.
Format detectFormat(const std::string& path);

// Throws a flaps::Error saying the source is not supported for proprietary formats.
void requireSupported(Format f, const std::string& path);

struct ImportOptions {
  Format format = Format::Unknown;  // Unknown: detectFormat
  int set = 1;                      // Universal files: the N in "modes,set=N"
  ReadLimits limits;
  UniversalReadOptions universal;
};

// All matrices of an OUTPUT4, DMIG, MAT, Matrix Market or Universal file (the latter as the
// matrices of a nodal set). ESA and ABCD files are read by their own modules.
std::vector<NamedMatrix> readMatrices(const std::string& path, const ImportOptions& opt = {});
// Name, size and kind of every matrix `readMatrices` would return.
std::vector<MatrixInfo> catalog(const std::string& path, const ImportOptions& opt = {});

}  // namespace flaps::formats
