// param with code=: see param_user.h.
#include "commands/param_user.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "flaps/commands/matrix_value.h"
#include "flaps/core/error.h"
#include "flaps/parameterizations/user_subroutine.h"
#include "flaps/parameters/definition.h"
#include "flaps/parameters/table.h"

namespace flaps::commands {

namespace fs = std::filesystem;
using parameterizations::ParameterizedPtr;
using parameterizations::UserSource;

namespace {

std::vector<lang::OptionInfo> userOptions() {
  return {{"code", "data block or file holding the subroutine (Fortran 77 or C++)"},
          {"entry", "name of the subroutine (default: the one named like the block, else the first)"},
          {"language", "fortran or c++ (default: from the file extension or the text)"},
          {"i", "the nominal matrix passed to the subroutine (default: zeros)"},
          {"o", "name of the output matrix, o=name{parameter definitions}"},
          {"size", "dimensions without an input: (rows, cols), integers or matrix names"},
          {"extra", "extra rows and columns appended to the input matrix"},
          {"datatype", "real or complex output (default: the matrix's declaration)"}};
}

bool isKnown(const std::string& key) {
  for (const auto& k : userOptions())
    if (k.name == key) return true;
  return false;
}

std::string definitionText(const lang::Option& sub) {
  if (!sub.rawText.empty()) return sub.rawText;
  return sub.key.text + (sub.value ? "=" + lang::text(*sub.value) : std::string());
}

// The line of the deck where data block `name` starts its text (the line after "name {{").
int dataBlockLine(const std::string& deck, const std::string& name) {
  std::ifstream f(deck);
  if (!f) return 0;
  std::string line;
  int n = 0, found = 0;
  while (std::getline(f, line)) {
    ++n;
    size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line.compare(b, name.size(), name) != 0) continue;
    std::string rest = line.substr(b + name.size());
    size_t r = rest.find_first_not_of(" \t");
    if (r == std::string::npos || rest.compare(r, 2, "{{") != 0) continue;
    if (rest.find_first_not_of(" \t\r", r + 2) == std::string::npos) found = n + 1;
  }
  return found;
}

UserSource sourceOf(const lang::Value& v, const Context& ctx, const SourceLoc& callLoc) {
  UserSource src;
  const std::string name = lang::text(v);
  const std::string path = ctx.resolveFile(name);
  std::ifstream f(path, std::ios::binary);
  if (!f) lang::fail(v, "code: no data block or file named \"" + name + "\"");
  std::stringstream s;
  s << f.rdbuf();
  src.text = s.str();
  src.origin.name = name;
  const bool block = !ctx.tmpDir.empty() && fs::path(path).parent_path() == fs::path(ctx.tmpDir);
  src.origin.dataBlock = block;
  if (block) {
    const int line = callLoc.file.empty() ? 0 : dataBlockLine(callLoc.file, name);
    src.origin.file = line > 0 ? callLoc.file : "data block " + name;
    src.origin.firstLine = line > 0 ? line : 1;
  } else {
    src.origin.file = path;
    src.origin.firstLine = 1;
  }
  return src;
}

// size=(rows, cols): integers or matrix names.
Eigen::Index dimensionOf(const std::string& item, bool rows, const Context& ctx, const lang::Value& at) {
  if (auto n = lang::parseNumber(item)) {
    if (n->imag() != 0.0 || n->real() < 1 || n->real() != std::floor(n->real()) || n->real() > 1e6)
      lang::fail(at, "size: " + item + " is not a dimension");
    return static_cast<Eigen::Index>(n->real());
  }
  db::Entry e = ctx.database.fetchOne(item, at.loc);
  auto p = parameterizations::asParameterized(e.object);
  if (!p) lang::fail(at, "size: \"" + item + "\" is not a matrix");
  return rows ? p->rows() : p->cols();
}

}  // namespace

bool isUserSubroutineParam(const lang::CommandCall& call) {
  for (const auto& o : call.options)
    if (o.form == lang::Option::Form::Keyword && o.key.text == "code" && o.key.quote == lang::Quote::None) return true;
  return false;
}

void runUserSubroutineParam(const lang::CommandCall& call, Context& ctx) {
  if (!ctx.parameters) throw Error("param: the job has no parameter table");
  auto& table = *ctx.parameters;
  lang::OptionReader opts(call, userOptions());
  const lang::Option* codeOpt = opts.find("code");
  if (!codeOpt->value) lang::fail(*codeOpt, "code= names the data block or file holding the subroutine");
  UserSource src = sourceOf(*codeOpt->value, ctx, call.loc);
  src.entry = opts.getString("entry", "");
  if (const auto* l = opts.find("language")) {
    const std::string t = l->value ? lang::text(*l->value) : "";
    if (t == "fortran" || t == "f77" || t == "Fortran") src.language = parameterizations::UserLanguage::Fortran;
    else if (t == "c++" || t == "cpp" || t == "C++") src.language = parameterizations::UserLanguage::Cpp;
    else lang::fail(*l, "language is fortran or c++");
  } else {
    src.language = parameterizations::detectLanguage(src.origin.name, src.text);
  }
  std::optional<bool> datatype;
  if (const auto* d = opts.find("datatype")) {
    const std::string t = d->value ? lang::text(*d->value) : "";
    if (t != "real" && t != "complex") lang::fail(*d, "datatype is real or complex");
    datatype = t == "complex";
  }
  const lang::Option* sizeOpt = opts.find("size");
  const lang::Option* extraOpt = opts.find("extra");
  const int64_t extra = extraOpt ? lang::toInt(*extraOpt->value) : 0;
  if (extraOpt && (!extraOpt->value || extra < 0 || extra > 100000)) lang::fail(*extraOpt, "extra= is a number of rows and columns, 0 or more");

  // The output name, and parameter definitions in its braces (10.15.4's o=Cont{gain...}).
  std::string out;
  if (const auto* o = opts.find("o")) {
    if (!o->value) lang::fail(*o, "o= names the output matrix");
    out = lang::text(*o->value);
    for (const auto& sub : o->value->options) {
      try {
        table.define(parameters::parseParameterDefinition(definitionText(sub), sub.loc));
      } catch (Error& e) {
        e.at(sub.loc);
        throw;
      }
    }
  }

  // The nominal matrix: i= or a bare matrix id; parameter definitions.
  const lang::Value* input = nullptr;
  lang::Value bare;
  for (const auto* o : opts.findAll("i")) {
    if (input) lang::fail(*o, "param with code= takes one input matrix (10.15.3); interpolate or combine in an earlier param");
    if (!o->value) lang::fail(*o, "i= names the input matrix");
    input = &*o->value;
  }
  for (const auto* o : opts.unused()) {
    if (o->form == lang::Option::Form::Parameter ||
        (o->form == lang::Option::Form::Keyword && o->value && table.contains(o->key.text))) {
      table.define(parameters::parseParameterDefinition(o->rawText.empty() ? definitionText(*o) : o->rawText, o->loc));
      opts.markUsed(o);
    } else if (o->form == lang::Option::Form::Keyword && o->value && o->key.quote == lang::Quote::None &&
               o->key.options.empty() && !isKnown(o->key.text)) {
      // A new parameter given a value (`eps = 1`), unless the word looks like a misspelt
      // option (left for rejectUnused's "did you mean").
      std::vector<std::string> known;
      for (const auto& k : userOptions()) known.push_back(k.name);
      const std::string near = nearestName(o->key.text, known);
      if (o->key.text.size() > 2 && near.size() > 2) continue;
      table.define(parameters::parseParameterDefinition(definitionText(*o), o->loc));
      opts.markUsed(o);
    } else if (o->form == lang::Option::Form::Keyword && !o->value) {
      bool isMatrix = false;
      try {
        isMatrix = !ctx.database.fetch(o->key.text, o->loc, true).empty();
      } catch (const Error&) {
      }
      if (!isMatrix) continue;
      if (input) lang::fail(*o, "param with code= takes one input matrix (10.15.3); interpolate or combine in an earlier param");
      bare = o->key;
      bare.loc = o->loc;
      input = &bare;
      opts.markUsed(o);
    } else if (o->form == lang::Option::Form::Element ||
               (o->form == lang::Option::Form::Keyword &&
                (o->key.text == "bmfgc" || o->key.text == "gc" || o->key.text == "sdgc" || o->key.text == "beta" ||
                 o->key.text == "abcd" || o->key.text == "degree" || o->key.text == "plot" || o->key.text == "mass"))) {
      lang::fail(*o, "param with code= takes no other parameterization; make the matrix in an earlier param and "
                     "pass it with i= (10.15.2: the subroutine is called last, with the result of the others), or "
                     "plot the result with param { i = <output>, o = <copy>, plot{...} }");
    }
  }
  opts.rejectUnused();

  ParameterizedPtr nominal;
  std::string inputName;
  if (input) {
    std::vector<ValueItem> items = valueItems(input->options);
    db::Entry e = ctx.database.fetchOne(lang::text(*input), input->loc);
    inputName = e.id.str();
    db::ObjectPtr obj = items.empty() && !input->hasOptions ? e.object : evaluatedMatrix(e, items, ctx, input->loc);
    nominal = parameterizations::asParameterized(obj);
    if (!nominal) lang::fail(*input, "\"" + inputName + "\" is not a matrix");
  }
  Eigen::Index rows = 0, cols = 0;
  if (sizeOpt) {
    if (nominal) lang::fail(*sizeOpt, "size= is for a matrix made from zeros; with an input the size is the input's plus extra=");
    if (!sizeOpt->value) lang::fail(*sizeOpt, "size=(rows, cols)");
    auto items = lang::toStringList(*sizeOpt->value);
    if (items.empty() || items.size() > 2) lang::fail(*sizeOpt, "size= is one or two dimensions");
    rows = dimensionOf(items[0], true, ctx, *sizeOpt->value);
    cols = dimensionOf(items.back(), false, ctx, *sizeOpt->value);
  } else if (nominal) {
    rows = nominal->rows();
    cols = nominal->cols();
  } else {
    throw Error("param: a subroutine with no input matrix needs size=(rows, cols) (10.15.3)", codeOpt->loc);
  }
  rows += extra;
  cols += extra;
  if (out.empty()) {
    if (inputName.empty()) throw Error("param: give the output name with o=", call.loc);
    out = db::MatrixId::parse(inputName, call.loc).name();
  }

  parameterizations::setUserDiagnostics(&ctx.err);
  std::shared_ptr<parameterizations::UserSubroutineMatrix> m;
  try {
    m = std::make_shared<parameterizations::UserSubroutineMatrix>(std::move(src), nominal, rows, cols, datatype, out);
    const SourceLoc at = codeOpt->value->loc;
    m->prepare(table, [&](const std::string& name) -> ParameterizedPtr {
      return parameterizations::asParameterized(ctx.database.fetchOne(name, at).object);
    });
  } catch (Error& e) {
    e.at(codeOpt->value->loc);
    throw;
  }
  *ctx.out << out << ": " << m->describe() << '\n';
  ctx.database.put(db::MatrixId::parse(out, call.loc), m);
}

}  // namespace flaps::commands
