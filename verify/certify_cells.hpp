// Cell-wise certificates of the planar servo loop (docs/certify.md section 9).
//
// One quadratic V for a whole calibration box fits none of its parameters well: at the issue's
// target box (+-10 %, +-10 px) one P certifies 0.16 % of its falsification bound, while the
// same machinery on a sub-box of +-1 %, +-1 px reaches 99 % (section 8). So the parameter box
// is cut into cells, each certified on its own (certify_servo on the cell: its own P chosen on
// the cell's linearisations, its own falsification, level and trees).
//
// The claim, per parameter: for every p of the box and every cell k that contains p (cells are
// closed boxes that tile the parameter box; a p on a shared face belongs to each of them and
// each claim holds), every start x of cell k's shell root with V_k(x) <= c_k converges to x_d
// under the reduced planar loop, every spot staying valid. For a p known only to lie in the box
// the certified set is the intersection of the cells' sets; the summary states how large it is.
//
// The search: breadth-first from the whole box (or from an initial grid, initial_depth). A cell
// is certified at the fixed level c = fraction * (its falsification bound)
// (CertifyOptions::level_fraction); its own parameter partition is capped at
// max_parameter_cells_per_cell and reaching the cap refuses it at once (the cell is too wide
// for one P). When refused, it is split at the middle of the parameter whose move changes the
// linearisation df/dx at x_d the most (relative to its norm), until `max_cells` leaves or
// `max_depth`. A cell that may not be split further is certified the ordinary way instead (the
// largest level of the ladder, its parameter partition up to servo.certify.max_parameter_cells:
// a smaller fraction, recorded). The budget (CertifyOptions::work_budget or
// budget_seconds) applies to each cell's certification.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <slvs/verify/certify_servo.hpp>

namespace slvs::inline verify {

struct CellCertifyOptions {
  ServoCertifyOptions servo;  // per cell; servo.certify.level must be unset
  double fraction = 0.9;      // each cell's level, as a fraction of its falsification bound
  int max_cells = 64;         // leaves of the cell tree
  int max_depth = 12;         // splits from the whole box to a cell
  // Splits made before any certification (halving each parameter in turn): 2^initial_depth
  // cells to start from (--cell-grid K: K halvings of every parameter, initial_depth = K m).
  int initial_depth = 0;
  // Each cell's own parameter partition (CertifyOptions::max_parameter_cells) is capped here:
  // a cell that needs more is too wide for one P and is split by the cell search instead.
  long max_parameter_cells_per_cell = 16;
  std::function<void(const std::string&)> progress;  // a line per cell; none when empty
};

struct CellTreeNode {
  int split_dim = -1;  // -1: a leaf (a cell)
  double split_value = 0.0;
};

struct CellsCertificate {
  std::string scenario_toml;
  std::vector<ServoParameterRange> parameters;  // the whole box
  double fraction = 0.9;                        // the target fraction
  std::vector<CellTreeNode> tree;               // preorder over the parameter box
  std::vector<ServoCertificate> cells;          // the leaves, in preorder
  CertifyVerdict verdict = CertifyVerdict::kFailed;
  std::string detail;
  long work = 0;  // boxes and points of every cell's certification (tried cells included)
  long cells_tried = 0;
  double seconds = 0.0;
};

// Throws ServoError like certify_servo, AnalysisError for bad options (naming the option).
CellsCertificate certify_servo_cells(const Scenario& scenario,
                                     const std::vector<ServoParameterRange>& parameters,
                                     const CellCertifyOptions& options = {});

// certificate.json, format "slvs-cell-certificate-1" (docs/certify.md section 9): the box, the
// cell tree and, per cell, a complete "slvs-certificate-1" certificate.
std::string cells_certificate_json(const CellsCertificate& certificate);

// The first cell (in preorder) that holds the box's centre (0 when there are no cells).
std::size_t centre_cell(const CellsCertificate& certificate);

// The level of a cell as a fraction of its falsification bound (0 when not certified).
double level_fraction_of(const ServoCertificate& cell);

}  // namespace slvs::inline verify
