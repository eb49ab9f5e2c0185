#include "commands/merge.h"

#include <sstream>

namespace flaps::commands {

using Eigen::Index;

namespace {

std::string dims(Index r, Index c) { return std::to_string(r) + " by " + std::to_string(c); }

// One output: out{rows=(a, b, 0, c)} or out{col=(...)}.
db::ObjectPtr mergeOne(const lang::Option& o, const lang::Option& list, bool byRows, Context& ctx) {
  std::vector<std::string> names = lang::toStringList(*list.value);
  if (names.empty()) lang::fail(list, "merge: empty list");
  std::vector<db::Entry> parts;
  std::vector<bool> zero;
  for (const std::string& n : names) {
    if (n == "0") {
      parts.push_back({});
      zero.push_back(true);
      continue;
    }
    parts.push_back(ctx.database.fetchOne(n, list.value->loc));
    zero.push_back(false);
  }
  // Non-numeric kinds: concatenate their lists (rows only).
  const db::Object* first = nullptr;
  for (size_t i = 0; i < parts.size(); ++i)
    if (!zero[i]) {
      first = parts[i].object.get();
      break;
    }
  if (!first) lang::fail(list, "merge: the list has only zeros");
  std::string kind = first->kind();
  if (kind == "nodes" || kind == "freedoms" || kind == "subset") {
    if (!byRows) lang::fail(list, "merge: " + kind + " can be merged by rows only");
    for (size_t i = 0; i < parts.size(); ++i) {
      if (zero[i]) lang::fail(list, "merge: 0 (a zero row) cannot be merged into " + kind);
      if (parts[i].object->kind() != kind)
        lang::fail(list, "merge: \"" + parts[i].id.str() + "\" is a " + parts[i].object->kind() + ", not " + kind);
    }
    if (kind == "nodes") {
      auto out = std::make_shared<db::Nodes>();
      for (auto& p : parts) {
        auto& n = static_cast<const db::Nodes&>(*p.object).nodes;
        out->nodes.insert(out->nodes.end(), n.begin(), n.end());
      }
      return out;
    }
    if (kind == "freedoms") {
      auto out = std::make_shared<db::Freedoms>();
      for (auto& p : parts) {
        auto& f = static_cast<const db::Freedoms&>(*p.object).freedoms;
        out->freedoms.insert(out->freedoms.end(), f.begin(), f.end());
      }
      return out;
    }
    auto out = std::make_shared<db::Subset>();
    for (auto& p : parts) {
      auto& s = static_cast<const db::Subset&>(*p.object).nodeNumbers;
      out->nodeNumbers.insert(out->nodeNumbers.end(), s.begin(), s.end());
    }
    return out;
  }

  // Matrices: every block must agree in the other dimension.
  std::vector<Eigen::MatrixXcd> blocks(parts.size());
  bool complex = false;
  Index common = -1;
  std::string commonFrom;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (zero[i]) continue;
    const db::Object& obj = *parts[i].object;
    if (auto* m = dynamic_cast<const db::Matrix*>(&obj)) {
      blocks[i] = m->asComplex();
      complex = complex || m->isComplex();
    } else if (auto* s = dynamic_cast<const db::SparseMatrix*>(&obj)) {
      blocks[i] = s->isComplex() ? Eigen::MatrixXcd(s->complex()) : Eigen::MatrixXd(s->real()).cast<std::complex<double>>();
      complex = complex || s->isComplex();
    } else {
      lang::fail(list, "merge: \"" + parts[i].id.str() + "\" is a " + obj.kind() + ", which cannot be merged with matrices");
    }
    Index other = byRows ? blocks[i].cols() : blocks[i].rows();
    if (common < 0) {
      common = other;
      commonFrom = parts[i].id.str();
    } else if (other != common) {
      lang::fail(list, std::string("merge: \"") + parts[i].id.str() + "\" is " + dims(blocks[i].rows(), blocks[i].cols()) +
                           " but \"" + commonFrom + "\" has " + std::to_string(common) + (byRows ? " columns" : " rows") +
                           ": block " + (byRows ? "rows need the same number of columns" : "columns need the same number of rows"));
    }
  }
  for (size_t i = 0; i < parts.size(); ++i)
    if (zero[i]) blocks[i] = byRows ? Eigen::MatrixXcd::Zero(1, common) : Eigen::MatrixXcd::Zero(common, 1);
  Index total = 0;
  for (auto& b : blocks) total += byRows ? b.rows() : b.cols();
  Eigen::MatrixXcd out = byRows ? Eigen::MatrixXcd(total, common) : Eigen::MatrixXcd(common, total);
  Index at = 0;
  for (auto& b : blocks) {
    if (byRows) out.middleRows(at, b.rows()) = b;
    else out.middleCols(at, b.cols()) = b;
    at += byRows ? b.rows() : b.cols();
  }
  (void)o;
  if (complex) return std::make_shared<db::Matrix>(std::move(out));
  return std::make_shared<db::Matrix>(Eigen::MatrixXd(out.real()));
}

}  // namespace

void MergeCommand::run(const lang::CommandCall& call, Context& ctx) {
  if (call.options.empty()) throw Error("merge: nothing to merge (write merge { out{rows=(a, b)} })", call.loc);
  for (const lang::Option& o : call.options) {
    if (o.form != lang::Option::Form::Keyword || o.value || o.key.options.empty())
      lang::fail(o, "merge: expected 'output{rows=(a, b, ...)}' or 'output{col=(a, b, ...)}'");
    const lang::Option* rows = nullptr;
    const lang::Option* cols = nullptr;
    for (const lang::Option& k : o.key.options) {
      if (k.key.text == "rows" || k.key.text == "row") {
        if (rows) lang::fail(k, "merge: rows given twice");
        rows = &k;
      } else if (k.key.text == "col" || k.key.text == "cols") {
        if (cols) lang::fail(k, "merge: col given twice");
        cols = &k;
      } else {
        std::string near = nearestName(k.key.text, {"rows", "col"});
        lang::fail(k, "merge: unknown option '" + k.key.text + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
    }
    if (rows && cols) lang::fail(*cols, "merge: give rows or col, not both");
    const lang::Option* list = rows ? rows : cols;
    if (!list) lang::fail(o, "merge: give rows=(...) or col=(...)");
    if (!list->value) lang::fail(*list, "merge: " + list->key.text + " needs a list of matrix names");
    db::ObjectPtr out = mergeOne(o, *list, rows != nullptr, ctx);
    db::MatrixId id = db::MatrixId::parse(o.key.text, o.key.loc);
    if (id.name().empty() || id.ellipsis()) lang::fail(o, "merge: the output must be a matrix name, not a pattern");
    *ctx.out << "  " << id.str() << ": " << out->describe() << '\n';
    ctx.database.put(id, out);
  }
}

}  // namespace flaps::commands
