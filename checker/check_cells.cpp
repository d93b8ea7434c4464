// The checker of cell-wise certificates ("slvs-cell-certificate-1", docs/certify.md section 9):
// the cells tile the parameter box, each is a complete certificate of the same scenario over
// exactly its cell, and each passes the checker on its own (check_certificate.hpp).
#include <slvs/checker/check_cells.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

namespace slvs::inline checker::detail {
namespace {

// The cells' boxes, read from the preorder tree over the parameter box: a leaf is "cell", an
// internal node [dim, value] with value strictly inside the node's box along dim (lower child
// first). Malformed trees are rejected (bad()).
std::vector<CBox> read_cell_tree(const json& tree, const CBox& root) {
  if (!tree.is_array() || tree.empty()) bad("cell_tree: expected a non-empty array");
  std::vector<CBox> leaves;
  std::vector<CBox> stack{root};
  std::size_t i = 0;
  while (!stack.empty()) {
    if (i >= tree.size()) bad("cell_tree: ends before every node has its children");
    const CBox b = stack.back();
    stack.pop_back();
    const json& node = tree[i];
    const std::string where = "cell_tree[" + std::to_string(i) + "]";
    ++i;
    if (node.is_string()) {
      if (node != "cell") bad(where + ": a leaf must be \"cell\"");
      leaves.push_back(b);
      continue;
    }
    if (!node.is_array() || node.size() != 2 || !node[0].is_number_integer())
      bad(where + ": expected \"cell\" or [dim, value]");
    const long k = node[0].get<long>();
    if (k < 0 || k >= b.dim()) bad(where + ": dim out of range");
    const double v = number(node[1], where + " value");
    if (!(b.lo(k) < v && v < b.hi(k))) bad(where + ": the split value is not inside the box");
    CBox lower = b, upper = b;
    lower.hi(k) = v;
    upper.lo(k) = v;
    stack.push_back(upper);
    stack.push_back(lower);
  }
  if (i != tree.size()) bad("cell_tree: nodes after the tree is complete");
  return leaves;
}

}  // namespace

CheckResult check_cells(const json& j, const CheckOptions& options,
                        const std::function<CheckResult(const json&)>& check_one) {
  if (auto failed = unless_certified(j)) {
    failed->system = "cells";
    return *failed;
  }
  CheckResult res;
  res.system = "cells";
  const json& scenario = field(j, "scenario_toml", "");
  if (!scenario.is_string()) bad("scenario_toml: expected a string");
  std::vector<std::string> keys;
  const CBox root = read_parameter_box(field(j, "parameters", ""), "parameters", keys);
  if (keys.empty()) bad("parameters: expected a non-empty array");
  const std::vector<CBox> boxes = read_cell_tree(field(j, "cell_tree", ""), root);
  const json& cells = field(j, "cells", "");
  if (!cells.is_array()) bad("cells: expected an array");
  if (cells.size() != boxes.size())
    bad("cells: " + std::to_string(cells.size()) + " certificates for the " +
        std::to_string(boxes.size()) + " leaves of cell_tree");
  // The structure of every cell first (cheap), then each cell's claims.
  res.ok = true;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const std::string name = "cell " + std::to_string(c);
    auto fail = [&](const std::string& why) {
      ++res.failed;
      res.ok = false;
      if (long(res.failures.size()) < options.max_failures)
        res.failures.push_back(name + ": " + why);
    };
    const json& cell = cells[c];
    if (!cell.is_object()) bad("cells[" + std::to_string(c) + "]: expected an object");
    // The same system: the scenario text, byte for byte, and the servo kind.
    if (field(cell, "scenario_toml", name + ".") != scenario) {
      fail("its scenario_toml is not the certificate's");
      continue;
    }
    const json& kind = field(field(cell, "system", name + "."), "kind", name + ".system.");
    if (kind != "servo_planar") {
      fail("system.kind: expected \"servo_planar\"");
      continue;
    }
    // Exactly its leaf's box, the parameters in the same order.
    std::vector<std::string> cell_keys;
    const CBox box =
        read_parameter_box(field(cell, "parameters", name + "."), name + ".parameters", cell_keys);
    if (cell_keys != keys || box.lo != boxes[c].lo || box.hi != boxes[c].hi)
      fail("its parameters are not its leaf's box " + box_text(boxes[c]));
  }
  if (!res.ok) return res;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (options.progress)
      std::fprintf(stderr, "check-certificate: cell %zu of %zu, %s\n", c + 1, cells.size(),
                   box_text(boxes[c]).c_str());
    const CheckResult r = check_one(cells[c]);
    res.shell_leaves += r.shell_leaves;
    res.local_leaves += r.local_leaves;
    res.evaluations += r.evaluations;
    res.samples += r.samples;
    if (!r.ok) {
      res.ok = false;
      res.failed += std::max(r.failed, 1L);
      for (const std::string& f : r.failures)
        if (long(res.failures.size()) < options.max_failures)
          res.failures.push_back("cell " + std::to_string(c) + ": " + f);
      if (options.stop_at_first_failure) break;
    }
  }
  return res;
}

}  // namespace slvs::inline checker::detail
