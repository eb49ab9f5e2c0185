// Format detection, catalog and the import dispatcher; see detect.h.
#include "flaps/formats/detect.h"

#include <fstream>

#include "flaps/formats/dmig.h"
#include "flaps/formats/matfile.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/formats/op4.h"
#include "util.h"

namespace flaps::formats {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string extensionOf(const std::string& path) {
  size_t slash = path.find_last_of("/\\");
  size_t dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot + 1));
}

}  // namespace

std::string formatName(Format f) {
  switch (f) {
    case Format::Output4: return "output4";
    case Format::Dmig: return "dmig";
    case Format::MatFile: return "matlab";
    case Format::MatrixMarket: return "matrix market";
    case Format::Universal: return "universal";
    case Format::Esa: return "esa";
    case Format::Abcd: return "abcd";
    case Format::NastranDatabase: return "nastran/bap database";
    case Format::Elfini: return "elfini";
    case Format::Atlas: return "atlas";
    default: return "unknown";
  }
}

Format formatFromName(const std::string& n0) {
  std::string n = lower(n0);
  if (n == "output4" || n == "op4") return Format::Output4;
  if (n == "dmig") return Format::Dmig;
  if (n == "matlab" || n == "mat" || n == "matfile") return Format::MatFile;
  if (n == "matrix market" || n == "matrixmarket" || n == "mm" || n == "mtx") return Format::MatrixMarket;
  if (n == "universal" || n == "uf" || n == "unv" || n == "uff") return Format::Universal;
  if (n == "esa") return Format::Esa;
  if (n == "abcd") return Format::Abcd;
  if (n == "bap" || n == "nastran" || n == "dbmaster") return Format::NastranDatabase;
  if (n == "elfini" || n == "nf") return Format::Elfini;
  if (n == "atlas" || n == "apex") return Format::Atlas;
  return Format::Unknown;
}

Format formatFromExtension(const std::string& path) {
  const std::string e = extensionOf(path);
  if (e == "op4") return Format::Output4;
  if (e == "dmig" || e == "pch" || e == "bdf" || e == "dat" || e == "blk") return Format::Dmig;
  if (e == "mat") return Format::MatFile;
  if (e == "mm" || e == "mtx") return Format::MatrixMarket;
  if (e == "uf" || e == "unv" || e == "uff") return Format::Universal;
  if (e == "esa") return Format::Esa;
  if (e == "abcd") return Format::Abcd;
  if (e == "nf") return Format::Elfini;
  if (e == "master" || e == "dball" || e == "xdb" || e == "op2") return Format::NastranDatabase;
  return Format::Unknown;
}

Format formatFromContent(std::string_view head) {
  if (looksLikeMatFile(head)) return Format::MatFile;
  if (looksLikeMatrixMarket(head)) return Format::MatrixMarket;
  if (looksLikeBinaryOp4(head)) return Format::Output4;
  if (looksLikeUniversal(head)) return Format::Universal;
  if (looksLikeTextOp4(head)) return Format::Output4;
  if (looksLikeDmig(head)) return Format::Dmig;
  return Format::Unknown;
}

Format detectFormat(const std::string& path) {
  const Format byExt = formatFromExtension(path);
  if (byExt == Format::NastranDatabase || byExt == Format::Elfini) return byExt;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open '" + path + "'", SourceLoc{path, 0, 0, {}, {}});
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  // A binary OUTPUT4 file must be read whole to check its frame; the head is enough to
  // recognise the first record, which is all formatFromContent looks at.
  const Format byContent = formatFromContent(head);
  if (byContent != Format::Unknown) return byContent;
  return byExt;
}

void requireSupported(Format f, const std::string& path) {
  switch (f) {
    case Format::NastranDatabase:
      throw Error(path + ": NASTRAN/BAP databases are not supported (they need the vendor's toolkit); "
                  "write the matrices with OUTPUT4 or DMIG and import that file", SourceLoc{path, 0, 0, {}, {}});
    case Format::Elfini:
      throw Error(path + ": Elfini neutral files and databases are not supported", SourceLoc{path, 0, 0, {}, {}});
    case Format::Atlas:
      throw Error(path + ": ATLAS files are not supported", SourceLoc{path, 0, 0, {}, {}});
    case Format::Unknown:
      throw Error(path + ": cannot tell the format of this file; give format=", SourceLoc{path, 0, 0, {}, {}});
    default:
      return;
  }
}

std::vector<NamedMatrix> readMatrices(const std::string& path, const ImportOptions& opt) {
  const Format f = opt.format != Format::Unknown ? opt.format : detectFormat(path);
  requireSupported(f, path);
  switch (f) {
    case Format::Output4: return readOp4(path, opt.limits);
    case Format::Dmig: return readDmig(path, opt.limits);
    case Format::MatFile: return readMatFile(path, opt.limits);
    case Format::MatrixMarket: return {readMatrixMarket(path, opt.limits)};
    case Format::Universal: return nodalSetMatrices(readUniversal(path, opt.universal), opt.set);
    default:
      throw Error(path + ": " + formatName(f) + " files are read by their own import path, not as matrices",
                  SourceLoc{path, 0, 0, {}, {}});
  }
}

std::vector<MatrixInfo> catalog(const std::string& path, const ImportOptions& opt) {
  const Format f = opt.format != Format::Unknown ? opt.format : detectFormat(path);
  std::vector<MatrixInfo> out;
  ImportOptions o = opt;
  o.format = f;
  for (const NamedMatrix& m : readMatrices(path, o)) {
    std::string d = formatName(f);
    if (f == Format::Output4 || f == Format::Dmig) {
      d += " form " + std::to_string(m.form);
    }
    d += m.precision == Precision::Single ? ", single" : ", double";
    d += m.isSparse() ? ", sparse (" + std::to_string(m.nonZeros()) + " stored)" : ", dense";
    out.push_back(describe(m, d));
  }
  return out;
}

}  // namespace flaps::formats
