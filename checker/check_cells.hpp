// Cell-wise certificates in the checker (check_cells.cpp, docs/certify.md section 9). Internal to
// check_certificate (check_certificate.hpp).
//
// A cell certificate ("slvs-cell-certificate-1") passes when its verdict is "certified", its
// cell_tree (preorder over the parameter box: "cell" leaves, [dim, value] splits strictly inside
// their box) tiles the box, there is one certificate per leaf, each names the same scenario (the
// same scenario_toml text) and the servo system, its parameters are exactly its leaf's box (keys
// in the same order, bounds equal), and each passes `check_one` (the checker of one
// "slvs-certificate-1"). What it proves: for every p of the box and every cell containing p,
// that cell's claim (its V, level and shell root). The summary's fractions are not checked.
#pragma once

#include <functional>

#include <slvs/checker/check_common.hpp>

namespace slvs::inline checker::detail {

CheckResult check_cells(const json& certificate, const CheckOptions& options,
                        const std::function<CheckResult(const json&)>& check_one);

}  // namespace slvs::inline checker::detail
