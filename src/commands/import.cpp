#include "commands/import.h"

#include <filesystem>
#include <optional>

#include "commands/print.h"
#include "flaps/formats/detect.h"
#include "flaps/formats/esa.h"
#include "flaps/solutions/solution.h"
#include "flaps/formats/universal.h"

namespace flaps::commands {

namespace {

// A Universal file's nodal set as database objects (decisions.md): nodes,
// freedoms, modes (one column per mode), freqs and connectivity, all with set=N.
std::vector<db::Entry> nodalSetEntries(const formats::NodalSet& s, int set) {
  auto id = [&](const char* name) {
    db::MatrixId m(name);
    m.setAttribute("set", std::to_string(set));
    return m;
  };
  std::vector<db::Entry> out;
  auto nodes = std::make_shared<db::Nodes>();
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const auto& n = s.nodes[i];
    nodes->nodes.push_back({n.id, n.x, n.y, n.z, n.dispCs, static_cast<int64_t>(i) + 1});
  }
  out.push_back({id("nodes"), nodes});
  auto fr = std::make_shared<db::Freedoms>();
  for (const auto& f : s.freedoms) {
    if (f.dof < 1 || f.dof > 6)
      throw Error("import: freedom " + std::to_string(f.node) + "/" + std::to_string(f.dof) +
                  " is a scalar point, which the freedoms kind cannot hold");
    fr->freedoms.push_back({f.node, f.dof});
  }
  if (!fr->freedoms.empty()) out.push_back({id("freedoms"), fr});
  formats::NamedMatrix modes;
  modes.data = s.modes;
  if (modes.rows() > 0 && modes.cols() > 0) out.push_back({id("modes"), fromNamedMatrix(modes)});
  if (!s.frequencies.empty()) {
    Eigen::VectorXd f = Eigen::Map<const Eigen::VectorXd>(s.frequencies.data(),
                                                          static_cast<Eigen::Index>(s.frequencies.size()));
    out.push_back({id("freqs"), std::make_shared<db::Matrix>(Eigen::MatrixXd(f))});
  }
  if (!s.connectivity.empty())
    out.push_back({id("connectivity"), std::make_shared<db::IntArray>(s.connectivity)});
  return out;
}

// The nodal set of DMIG matrices: the (grid, component) labels of their rows as
// freedoms,set=N, so that eigen{set=N}, gyro and extract find the model's
// freedoms. The square matrices (stiffness, mass, damping) must share one set of
// labels; rectangular ones (loads) have their own columns and are not consulted.
std::optional<db::Entry> dmigFreedoms(const std::vector<formats::NamedMatrix>& ms, int set, const std::string& file) {
  const formats::NamedMatrix* first = nullptr;
  for (const auto& m : ms) {
    if (m.rowLabels.empty() || m.rows() != m.cols()) continue;
    if (!first) {
      first = &m;
      continue;
    }
    if (m.rowLabels != first->rowLabels)
      throw Error("import: the DMIG matrices " + first->name + " (" + std::to_string(first->rows()) + " freedoms) and " + m.name +
                  " (" + std::to_string(m.rows()) + ") in " + file +
                  " have different row freedoms, so no one nodal set fits both; import them from separate files with different set=");
  }
  if (!first) return std::nullopt;
  auto fr = std::make_shared<db::Freedoms>();
  for (const auto& f : first->rowLabels) {
    // The freedoms kind holds grid components 1-6 only; a scalar or extra point
    // (component 0) would lose its meaning in it.
    if (f.dof < 1 || f.dof > 6)
      throw Error("import: DMIG " + first->name + " in " + file + " has the scalar point " + std::to_string(f.node) + " (component " +
                  std::to_string(f.dof) + "), which freedoms,set=" + std::to_string(set) + " cannot hold");
    fr->freedoms.push_back({f.node, f.dof});
  }
  db::MatrixId id("freedoms");
  id.setAttribute("set", std::to_string(set));
  return db::Entry{id, fr};
}

// An ESA file as a solution (10.12.2): curves and parameters as written, no
// generalized coordinates. Target points keep their flag; the file does not say
// which parameter reached its target, so they answer for any (decisions.md
// checkTarget/targetValues).
std::shared_ptr<solutions::Solution> esaSolution(const std::vector<formats::EsaCurve>& curves, const std::string& id) {
  auto sol = std::make_shared<solutions::Solution>();
  sol->id = id;
  for (const auto& c : curves)
    for (const auto& p : c.params)
      if (sol->column(p.name) < 0) sol->params.push_back({p.name, p.description, p.units});
  for (const auto& c : curves) {
    solutions::SolutionCurve sc;
    sc.mode = c.mode;
    sc.cut = c.cut;
    sc.termination = "imported from an ESA file";
    for (int i = 0; i < c.rows(); ++i) {
      solutions::SolutionPoint sp;
      sp.values = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(sol->params.size()), std::nan(""));
      for (size_t j = 0; j < c.params.size(); ++j)
        sp.values(sol->column(c.params[j].name)) = c.values(i, static_cast<Eigen::Index>(j));
      if (static_cast<size_t>(i) < c.target.size() && c.target[static_cast<size_t>(i)])
        sp.kind = solutions::PointKind::Target;
      sc.points.push_back(std::move(sp));
    }
    sol->curves.push_back(std::move(sc));
  }
  return sol;
}

}  // namespace

std::vector<lang::OptionInfo> ImportCommand::options() const {
  return {{"i", "file to import (or give the file name alone)"},
          {"format", "mm, output4, dmig, matlab, universal (default: from the extension or contents)"},
          {"set", "Universal files: the N of nodes,set=N ...; DMIG files: of freedoms,set=N (default 1)"},
          {"id", "ESA files: the solution id (default: the file's base name)"},
          {"runid", "ESA files: run ids to import (regular expressions)"},
          {"param", "ESA files: parameters to import (regular expressions)"}};
}

void ImportCommand::run(const lang::CommandCall& call, Context& ctx) {
  lang::OptionReader opts(call, options());
  std::vector<std::pair<std::string, SourceLoc>> files;
  if (const lang::Option* o = opts.find("i")) {
    if (!o->value) lang::fail(*o, "i= needs a file name");
    for (const auto& p : lang::toStringList(*o->value)) files.emplace_back(p, o->value->loc);
  }
  formats::ImportOptions io;
  if (const lang::Option* o = opts.find("format")) {
    if (!o->value) lang::fail(*o, "format= needs a format name");
    std::string f = lang::text(*o->value);
    io.format = (f == "mm" || f == "matrix market" || f == "matrixmarket")
                    ? formats::Format::MatrixMarket
                    : formats::formatFromName(f);
    if (io.format == formats::Format::Unknown) lang::fail(*o->value, "unknown import format \"" + f + "\"");
  }
  int64_t set = opts.getInt("set", 1);
  io.set = static_cast<int>(set);
  const std::string esaId = opts.getString("id", "");
  formats::EsaSelection esaSelect;
  esaSelect.runid = opts.getStringList("runid");
  esaSelect.param = opts.getStringList("param");
  for (const lang::Option* o : opts.unused()) {
    if (o->form != lang::Option::Form::Keyword || o->value) continue;
    for (const auto& p : lang::toStringList(o->key)) files.emplace_back(p, o->key.loc);
    opts.markUsed(o);
  }
  opts.rejectUnused();
  if (files.empty()) throw Error("import needs a file name: import{file.mm} or import{i=file.mm}", call.loc);
  for (const auto& [name, loc] : files) {
    std::string path = ctx.resolveFile(name);
    std::vector<db::Entry> entries;
    try {
      if (!std::filesystem::exists(path)) throw Error("import: no such file \"" + name + "\"");
      formats::Format f = io.format != formats::Format::Unknown ? io.format : formats::detectFormat(path);
      if (f == formats::Format::Esa) {
        const std::string id = esaId.empty() ? std::filesystem::path(name).stem().string() : esaId;
        auto sol = esaSolution(formats::readEsa(path, esaSelect), id);
        entries.push_back({solutions::solutionId(id), sol});
        entries.push_back({solutions::targetId(id), std::make_shared<db::Matrix>(sol->targetMatrix())});
      } else if (f == formats::Format::Universal) {
        entries = nodalSetEntries(formats::readUniversal(path, io.universal), io.set);
      } else {
        formats::ImportOptions one = io;
        one.format = f;
        const auto matrices = formats::readMatrices(path, one);
        if (f == formats::Format::Dmig)
          if (auto fr = dmigFreedoms(matrices, io.set, name)) entries.push_back(*fr);
        for (const auto& m : matrices) {
          // Matrix Market: "% mid:" gives the id, else the file's base name (decisions.md).
          std::string idText = m.name.empty() ? std::filesystem::path(name).stem().string() : m.name;
          db::MatrixId id;
          try {
            id = db::MatrixId::parse(idText);
          } catch (const Error&) {
            id = db::MatrixId(std::filesystem::path(name).stem().string());
          }
          if (id.name().empty() || id.ellipsis())
            throw Error("import: \"" + idText + "\" in " + name + " is not a usable matrix id");
          entries.push_back({id, fromNamedMatrix(m)});
        }
      }
    } catch (const Error& e) {
      throw Error(e.what(), e.where().known() ? e.where() : loc);
    }
    for (const auto& e : entries) {
      ctx.database.put(e.id, e.object);
      *ctx.out << "imported " << e.id.str() << ' ' << e.object->describe() << " from " << name << '\n';
    }
  }
}

}  // namespace flaps::commands
