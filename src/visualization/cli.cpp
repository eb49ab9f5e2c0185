// apex vis / matview / amvis (see cli.h for the synopsis).
#include "flaps/visualization/cli.h"

#include <sys/stat.h>

#include <charconv>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "flaps/formats/esa.h"
#include "flaps/formats/matrix_market.h"
#include "flaps/formats/universal.h"
#include "flaps/visualization/animode.h"
#include "flaps/visualization/matview.h"
#include "flaps/visualization/curve_plot.h"
#include "flaps/visualization/plot.h"

namespace flaps::visualization {

namespace {

struct Usage : Error {
  using Error::Error;
};

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string baseName(const std::string& path) {
  std::string b = path.substr(path.find_last_of('/') + 1);
  auto dot = b.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? b : b.substr(0, dot);
}

double number(const std::string& opt, const std::string& v) {
  double d = 0;
  const char* b = v.data() + (!v.empty() && v[0] == '+');
  auto r = std::from_chars(b, v.data() + v.size(), d);
  if (r.ec != std::errc() || r.ptr != v.data() + v.size() || !std::isfinite(d))
    throw Usage(opt + " needs a number, not \"" + v + "\"");
  return d;
}

int integer(const std::string& opt, const std::string& v, int lo, int hi) {
  int d = 0;
  auto r = std::from_chars(v.data(), v.data() + v.size(), d);
  if (r.ec != std::errc() || r.ptr != v.data() + v.size() || d < lo || d > hi)
    throw Usage(opt + " needs an integer " + std::to_string(lo) + ".." + std::to_string(hi) + ", not \"" + v + "\"");
  return d;
}

void parseSize(const std::string& v, int& w, int& h) {
  auto x = v.find('x');
  if (x == std::string::npos) throw Usage("-size needs WxH, e.g. 960x640");
  w = integer("-size", v.substr(0, x), 100, 20000);
  h = integer("-size", v.substr(x + 1), 80, 20000);
}

// Runs a viewer body, turning errors into messages and exit codes.
template <class F>
int guarded(const char* cmd, F&& body) {
  try {
    return body();
  } catch (const Usage& e) {
    std::cerr << "apex " << cmd << ": " << e.what() << "\n(apex " << cmd << " -h for usage)\n";
    return 2;
  } catch (const Error& e) {
    std::cerr << "apex " << cmd << ": " << (e.where().known() ? e.formatted() : std::string("error: ") + e.what())
              << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "apex " << cmd << ": error: " << e.what() << "\n";
    return 1;
  }
}

const char* kVisUsage =
    "usage: apex vis [-x xpar] [-y ypar] [options] file(s)\n"
    "  -x name|log  -y list|log  -xmin n -xmax n -ymin n -ymax n\n"
    "  -r runids  -color  -panels  -title text  -size WxH  -o file (or o=file; .png .svg .pdf .html)\n"
    "  without -y: the V-g/V-f pair (damping and frequency against speed) in two panels\n";

}  // namespace

std::vector<std::string> expandList(const std::string& text) {
  std::string s = text;
  // Outer parentheses are optional.
  s.erase(0, s.find_first_not_of(" \t"));
  s.erase(s.find_last_not_of(" \t") + 1);
  if (!s.empty() && s.front() == '(') {
    if (s.back() != ')') throw Error("unbalanced parentheses in list \"" + text + "\"");
    s = s.substr(1, s.size() - 2);
  }
  for (auto& c : s)
    if (c == ',') c = ' ';
  std::istringstream in(s);
  std::vector<std::string> w, out;
  for (std::string t; in >> t;) w.push_back(t);
  auto split = [&](const std::string& v, std::string& prefix, long& n) {
    size_t k = v.size();
    while (k > 0 && std::isdigit(static_cast<unsigned char>(v[k - 1]))) --k;
    if (k == v.size()) return false;
    prefix = v.substr(0, k);
    return std::from_chars(v.data() + k, v.data() + v.size(), n).ec == std::errc();
  };
  for (size_t i = 0; i < w.size(); ++i) {
    if (i + 2 < w.size() && w[i + 1] == "to") {
      std::string pa, pb;
      long a = 0, b = 0, step = 1;
      if (!split(w[i], pa, a) || !split(w[i + 2], pb, b) || pa != pb)
        throw Error("\"" + w[i] + " to " + w[i + 2] + "\": the ends must be the same name with different numbers");
      size_t used = 3;
      if (i + 4 < w.size() && w[i + 3] == "by") {
        auto r = std::from_chars(w[i + 4].data(), w[i + 4].data() + w[i + 4].size(), step);
        if (r.ec != std::errc() || step == 0) throw Error("bad \"by\" step \"" + w[i + 4] + "\"");
        used = 5;
      }
      if ((b - a) * step < 0) throw Error("list \"" + text + "\": the step goes the wrong way");
      if ((b - a) / step > 100000) throw Error("list \"" + text + "\" is too long");
      for (long v = a; step > 0 ? v <= b : v >= b; v += step) out.push_back(pa + std::to_string(v));
      i += used - 1;
    } else if (w[i] == "to" || w[i] == "by") {
      throw Error("misplaced \"" + w[i] + "\" in list \"" + text + "\"");
    } else {
      out.push_back(w[i]);
    }
  }
  return out;
}

int visMain(int argc, char** argv) {
  return guarded("vis", [&]() -> int {
    CurvePlotRequest request;
    std::vector<std::string> xs, ys, runids, files;
    std::optional<double> xmin, xmax, ymin, ymax;
    std::string out;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Usage(a + " needs a value");
        return argv[++i];
      };
      if (a == "-h" || a == "--help") { std::cout << kVisUsage; return 0; }
      if (a == "-x") for (auto& v : expandList(value())) xs.push_back(v);
      else if (a == "-y") for (auto& v : expandList(value())) ys.push_back(v);
      else if (a == "-r") for (auto& v : expandList(value())) runids.push_back(v);
      else if (a == "-xmin") xmin = number(a, value());
      else if (a == "-xmax") xmax = number(a, value());
      else if (a == "-ymin") ymin = number(a, value());
      else if (a == "-ymax") ymax = number(a, value());
      else if (a == "-color" || a == "-colour") request.colourPerSet = true;
      else if (a == "-panels") request.panels = true;
      else if (a == "-title") request.title = value();
      else if (a == "-size") parseSize(value(), request.width, request.height);
      else if (a == "-o") out = value();
      else if (a.rfind("o=", 0) == 0) out = a.substr(2);
      else if (a.size() > 1 && a[0] == '-') throw Usage("unknown option " + a);
      else files.push_back(a);
    }
    for (auto* list : {&xs, &ys}) {
      bool& log = list == &xs ? request.xlog : request.ylog;
      for (auto it = list->begin(); it != list->end();)
        if (*it == "log") { log = true; it = list->erase(it); } else ++it;
    }
    if (xs.size() > 1) throw Usage("only one x parameter can be plotted");
    if (files.empty()) throw Usage("no ESA files given");
    if (xmin.has_value() != xmax.has_value()) throw Usage("-xmin and -xmax go together");
    if (ymin.has_value() != ymax.has_value()) throw Usage("-ymin and -ymax go together");
    if (!xs.empty()) request.x = xs[0];
    request.y = ys;
    request.xRange.min = xmin;
    request.xRange.max = xmax;
    request.yRange.min = ymin;
    request.yRange.max = ymax;

    formats::EsaSelection sel;
    sel.runid = runids;
    std::vector<CurveSet> sets;
    for (const auto& file : files) {
      std::string path = file;
      if (!exists(path) && exists(path + ".esa")) path += ".esa";
      sets.push_back({baseName(path), formats::readEsa(path, sel)});
    }
    const Figure fig = curveFigure(sets, request);
    if (out.empty()) out = baseName(files[0]) + ".png";
    writeFigure(fig, out);
    size_t curves = 0;
    for (const auto& p : fig.panels) curves += p.series.size();
    std::cout << "vis: " << curves << " curve" << (curves == 1 ? "" : "s") << " written to " << out << "\n";
    return 0;
  });
}

int matviewMain(int argc, char** argv) {
  return guarded("matview", [&]() -> int {
    MatviewOptions opt;
    std::string file, out;
    bool titled = false;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Usage(a + " needs a value");
        return argv[++i];
      };
      if (a == "-h" || a == "--help") {
        std::cout << "usage: apex matview FILE.mm [-abs] [-gamma g] [-title t] [-o out.png|.svg|.pdf|.html]\n";
        return 0;
      }
      if (a == "-abs") opt.absolute = true;
      else if (a == "-gamma") opt.gamma = number(a, value());
      else if (a == "-title") { opt.title = value(); titled = true; }
      else if (a == "-o") out = value();
      else if (a.rfind("o=", 0) == 0) out = a.substr(2);
      else if (a.size() > 1 && a[0] == '-') throw Usage("unknown option " + a);
      else if (file.empty()) file = a;
      else throw Usage("only one matrix file at a time");
    }
    if (file.empty()) throw Usage("no matrix file given");
    if (!exists(file) && exists(file + ".mm")) file += ".mm";
    const formats::NamedMatrix mf = formats::readMatrixMarket(file);
    if (!titled) opt.title = mf.name;
    if (out.empty()) out = baseName(file) + ".png";
    if (mf.isComplex()) renderMatview(mf.toComplexDense(), out, opt);
    else renderMatview(Eigen::MatrixXd(mf.toComplexDense().real()), out, opt);
    std::cout << "matview: " << mf.name << " (" << mf.rows() << " x " << mf.cols() << ") written to " << out << "\n";
    return 0;
  });
}

int amvisMain(int argc, char** argv) {
  return guarded("amvis", [&]() -> int {
    AnimationOptions opt;
    std::string file, prefix;
    int mode = 1;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Usage(a + " needs a value");
        return argv[++i];
      };
      if (a == "-h" || a == "--help") {
        std::cout << "usage: apex amvis FILE[.uf] [-mode k] [-frames n] [-scale s] [-size WxH]\n"
                     "                  [-azimuth deg] [-elevation deg] [-o prefix]\n";
        return 0;
      }
      if (a == "-mode") mode = integer(a, value(), 1, 1000000);
      else if (a == "-azimuth") opt.azimuth = number(a, value());
      else if (a == "-elevation") opt.elevation = number(a, value());
      else if (a == "-frames") opt.frames = integer(a, value(), 1, 1000);
      else if (a == "-scale") opt.scale = number(a, value());
      else if (a == "-size") parseSize(value(), opt.width, opt.height);
      else if (a == "-o") prefix = value();
      else if (a.rfind("o=", 0) == 0) prefix = a.substr(2);
      else if (a.size() > 1 && a[0] == '-') throw Usage("unknown option " + a);
      else if (file.empty()) file = a;
      else throw Usage("only one Universal file at a time");
    }
    if (file.empty()) throw Usage("no Universal file given");
    // 10.21.5: the .uf extension may be left off.
    if (!exists(file) && exists(file + ".uf")) file += ".uf";
    // The picture does not depend on the length unit: keep the file's own numbers.
    formats::UniversalReadOptions ro;
    ro.applyUnits = false;
    const formats::NodalSet set = formats::readUniversal(file, ro);
    if (set.nodes.empty()) throw Error(file + ": no nodes (dataset 15 or 2411)");
    const Eigen::Index nmodes = std::visit([](const auto& a) { return Eigen::Index(a.cols()); }, set.modes);
    if (nmodes == 0) throw Error(file + ": no modes (dataset 55)");
    const ModeModel m = modeModel(set, static_cast<size_t>(mode - 1));
    if (prefix.empty()) prefix = baseName(file) + (nmodes > 1 ? "_mode" + std::to_string(mode) : "");
    const auto names = writeAnimationImages(m, opt, prefix);
    writeGltf(m, opt, prefix + ".gltf");
    std::cout << "amvis: " << m.title << " (" << set.nodes.size() << " nodes, " << connectivitySegments(m).size()
              << " lines, scale " << animationScale(m, opt) << "): " << names[0] << ", " << names[1] << " .. "
              << names.size() - 1 << " frames, " << prefix << ".gltf\n";
    return 0;
  });
}

}  // namespace flaps::visualization
