// param: see param.h and docs/param.md.
#include "commands/param.h"

#include <algorithm>
#include <map>
#include <set>

#include "flaps/core/error.h"
#include "flaps/parameterizations/parameterized.h"
#include "flaps/parameters/definition.h"
#include "flaps/parameters/table.h"

namespace flaps::commands {

namespace {

using parameterizations::ParameterizedMatrix;

// One input matrix with the parameter values it stands for.
struct Input {
  db::Entry entry;
  std::map<std::string, double> values;  // from {param=value} option-options (external units)
  SourceLoc loc;
};

// Splits "a{x=1}, "b,c=2"{y=3}, d" at top-level commas (outside quotes,
// parentheses and braces).
std::vector<std::string> splitTopLevel(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : s) {
    if (quote) {
      cur += c;
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '(' || c == '{' || c == '[') ++depth;
    if (c == ')' || c == '}' || c == ']') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
      continue;
    }
    cur += c;
  }
  if (!cur.empty()) out.push_back(cur);
  for (auto& x : out) {
    size_t b = x.find_first_not_of(" \t\n"), e = x.find_last_not_of(" \t\n");
    x = b == std::string::npos ? std::string() : x.substr(b, e - b + 1);
  }
  return out;
}

std::string unquote(std::string s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) s = s.substr(1, s.size() - 2);
  return s;
}

// "name{p=1, q=2}" -> name and the definitions inside the braces.
void splitItem(const std::string& item, std::string& name, std::vector<std::string>& defs) {
  defs.clear();
  size_t brace = std::string::npos;
  char quote = 0;
  for (size_t i = 0; i < item.size(); ++i) {
    char c = item[i];
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '{') {
      brace = i;
      break;
    }
  }
  if (brace == std::string::npos) {
    name = unquote(item);
    return;
  }
  name = unquote(item.substr(0, brace));
  size_t close = item.rfind('}');
  std::string inside = item.substr(brace + 1, close == std::string::npos ? std::string::npos : close - brace - 1);
  defs = splitTopLevel(inside);
}

bool isNumber(const std::string& s, double& v) {
  auto c = lang::parseNumber(s);
  if (!c || c->imag() != 0.0) return false;
  v = c->real();
  return true;
}

}  // namespace

std::vector<lang::OptionInfo> ParamCommand::options() const {
  return {{"i", "input matrix or list of input matrices"},
          {"o", "name of the output matrix"},
          {"degree", "spline degree (default 3); degree{p=1} per parameter"},
          {"smooth", "smoothing: 0 interpolates, large values approach least squares"},
          {"datatype", "real or complex output"}};
}

void ParamCommand::run(const lang::CommandCall& call, Context& ctx) {
  if (!ctx.parameters) throw Error("param: the job has no parameter table");
  auto& table = *ctx.parameters;
  lang::OptionReader opts(call, options());

  // Inputs: i= (repeatable, lists allowed) and bare matrix ids.
  std::vector<Input> inputs;
  auto addInputs = [&](const std::string& idText, const std::vector<std::string>& defTexts, const SourceLoc& loc) {
    auto entries = ctx.database.fetch(idText, loc);
    std::map<std::string, double> values;
    for (const auto& d : defTexts) {
      auto def = parameters::parseParameterDefinition(d, loc);
      if (def.rhs != parameters::ParameterDefinition::Rhs::Value || def.values.empty())
        throw Error("param: '" + d + "' must give one value for the parameter", loc);
      if (!table.contains(def.name)) {
        parameters::ParameterDefinition bare = def;
        bare.rhs = parameters::ParameterDefinition::Rhs::None;
        bare.values.clear();
        table.define(bare);
      }
      values[def.name] = def.values[0].real();
    }
    for (auto& e : entries) inputs.push_back({e, values, loc});
  };
  for (const auto* o : opts.findAll("i")) {
    opts.markUsed(o);
    if (!o->value) lang::fail(*o, "i= needs a matrix id or a list of them");
    std::string t = lang::text(*o->value);
    std::vector<std::string> items;
    if (!t.empty() && t.front() == '(' && t.back() == ')') items = splitTopLevel(t.substr(1, t.size() - 2));
    else items.push_back(o->value->quote == lang::Quote::None ? t : "\"" + t + "\"");
    for (const auto& item : items) {
      std::string name;
      std::vector<std::string> defs;
      splitItem(item, name, defs);
      for (const auto& sub : o->value->options) defs.push_back(sub.rawText.empty() ? sub.key.text + "=" + (sub.value ? lang::text(*sub.value) : "") : sub.rawText);
      addInputs(name, defs, o->value->loc);
    }
  }
  const std::string outName = opts.getString("o", "");
  const int degree = static_cast<int>(opts.getInt("degree", 3));
  std::map<std::string, int> degreeFor;
  if (const auto* o = opts.find("degree")) {
    const auto& sub = o->key.options.empty() && o->value ? o->value->options : o->key.options;
    for (const auto& s : sub) {
      if (!s.value) lang::fail(s, "degree{param=n} needs a degree");
      degreeFor[s.key.text] = static_cast<int>(lang::toInt(*s.value));
    }
  }
  const double smooth = opts.getReal("smooth", 0.0);
  const std::string datatype = opts.getString("datatype", "");
  if (!datatype.empty() && datatype != "real" && datatype != "complex")
    lang::fail(*opts.find("datatype"), "datatype is real or complex");

  std::vector<parameterizations::ElementEquation> elements;
  for (const auto* o : opts.unused()) {
    if (o->form == lang::Option::Form::Element) {
      auto rc = splitTopLevel(o->key.text);
      if (rc.size() != 2 || !o->value) lang::fail(*o, "an element option has the form [row,col] = equation");
      parameterizations::ElementEquation e;
      e.row = static_cast<int>(lang::toInt(lang::Value{rc[0], lang::Quote::None, {}, false, o->loc}));
      e.col = static_cast<int>(lang::toInt(lang::Value{rc[1], lang::Quote::None, {}, false, o->loc}));
      e.equation = parameters::Equation::parse(lang::text(*o->value), o->value->loc);
      for (const auto& n : e.equation.refs().parameters)
        if (!table.contains(n)) lang::fail(*o->value, "parameter '" + n + "' in the element equation is not defined");
      elements.push_back(std::move(e));
      opts.markUsed(o);
    } else if (o->form == lang::Option::Form::Keyword && !o->value) {
      // A bare matrix id: an input.
      std::vector<std::string> defs;
      for (const auto& sub : o->key.options) defs.push_back(sub.rawText.empty() ? sub.key.text + "=" + (sub.value ? lang::text(*sub.value) : "") : sub.rawText);
      addInputs(o->key.text, defs, o->loc);
      opts.markUsed(o);
    } else if (o->form == lang::Option::Form::Parameter ||
               (o->form == lang::Option::Form::Keyword && table.contains(o->key.text))) {
      table.define(parameters::parseParameterDefinition(o->rawText, o->loc));
      opts.markUsed(o);
    }
  }
  opts.rejectUnused();
  if (inputs.empty()) throw Error("param: no input matrices (i=...)", call.loc);

  // The interpolation parameters: {p=v} values, then the numeric attributes
  // whose values vary among the inputs (an attribute that is the same for all
  // inputs, like mach=0 in a single-Mach set, is not a dimension).
  std::vector<std::string> names;
  for (const auto& in : inputs)
    for (const auto& [n, v] : in.values)
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  std::map<std::string, std::set<double>> attrValues;
  std::set<std::string> nonNumeric;
  for (const auto& in : inputs)
    for (const auto& a : in.entry.id.attributes()) {
      double v;
      if (isNumber(a.value, v)) attrValues[a.name].insert(v);
      else nonNumeric.insert(a.name);
    }
  for (const auto& [n, vals] : attrValues)
    if (vals.size() > 1 && !nonNumeric.count(n) && std::find(names.begin(), names.end(), n) == names.end())
      names.push_back(n);

  auto matrixOf = [&](const Input& in, bool& isComplex) -> Eigen::MatrixXcd {
    if (auto m = std::dynamic_pointer_cast<const db::Matrix>(in.entry.object)) {
      isComplex = isComplex || m->isComplex();
      return m->asComplex();
    }
    if (auto p = std::dynamic_pointer_cast<const ParameterizedMatrix>(in.entry.object)) {
      isComplex = isComplex || p->isComplex();
      return p->evaluateAt(in.values, table);
    }
    throw Error("param: '" + in.entry.id.str() + "' is a " + in.entry.object->kind() + ", not a matrix", in.loc);
  };

  bool isComplex = false;
  ParameterizedMatrix result;
  if (names.empty()) {
    if (inputs.size() != 1)
      throw Error("param: " + std::to_string(inputs.size()) +
                      " input matrices but no parameter varies among them; give values as i=m{param=value}",
                  call.loc);
    Eigen::MatrixXcd m = matrixOf(inputs[0], isComplex);
    if (auto p = std::dynamic_pointer_cast<const ParameterizedMatrix>(inputs[0].entry.object))
      result = *p;
    else
      result = ParameterizedMatrix::constant(m, isComplex);
  } else {
    for (const auto& n : names)
      if (!table.contains(n)) table.define(n, call.loc);
    std::vector<std::vector<double>> points;
    std::vector<Eigen::MatrixXcd> data;
    for (const auto& in : inputs) {
      std::vector<double> pt;
      for (const auto& n : names) {
        auto it = in.values.find(n);
        if (it != in.values.end()) {
          pt.push_back(it->second);
          continue;
        }
        auto a = in.entry.id.attribute(n);
        double v;
        if (!a || !isNumber(*a, v))
          throw Error("param: input '" + in.entry.id.str() + "' has no value for parameter " + n, in.loc);
        pt.push_back(v);
      }
      points.push_back(std::move(pt));
      data.push_back(matrixOf(in, isComplex));
      if (data.back().rows() != data.front().rows() || data.back().cols() != data.front().cols())
        throw Error("param: input '" + in.entry.id.str() + "' is " + std::to_string(data.back().rows()) + " by " +
                        std::to_string(data.back().cols()) + ", the first input is " +
                        std::to_string(data.front().rows()) + " by " + std::to_string(data.front().cols()),
                    in.loc);
    }
    std::vector<parameterizations::AxisOptions> axes;
    for (const auto& n : names) {
      parameterizations::AxisOptions ao;
      ao.degree = degreeFor.count(n) ? degreeFor[n] : degree;
      ao.smooth = smooth;
      axes.push_back(ao);
    }
    try {
      result = ParameterizedMatrix::interpolation(
          parameterizations::TensorSpline::fromPoints(names, points, std::move(data), isComplex, axes));
    } catch (Error& e) {
      e.at(call.loc);
      throw;
    }
  }
  for (auto& e : elements) {
    if (e.row < 1 || e.col < 1 || e.row > result.rows() || e.col > result.cols())
      throw Error("param: element [" + std::to_string(e.row) + "," + std::to_string(e.col) + "] is outside the " +
                      std::to_string(result.rows()) + " by " + std::to_string(result.cols()) + " matrix",
                  call.loc);
    result.addElementEquation(std::move(e));
  }
  if (datatype == "complex") result.setComplex(true);
  if (datatype == "real") result.setComplex(false);

  std::string out = outName;
  if (out.empty()) {
    out = inputs.front().entry.id.name();
    for (const auto& in : inputs)
      if (in.entry.id.name() != out) throw Error("param: several input names; give the output name with o=", call.loc);
  }
  auto obj = std::make_shared<ParameterizedMatrix>(std::move(result));
  *ctx.out << out << ": " << obj->describe() << '\n';
  ctx.database.put(db::MatrixId::parse(out, call.loc), obj);
}

}  // namespace flaps::commands
