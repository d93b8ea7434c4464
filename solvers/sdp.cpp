#include <slvs/solvers/sdp.hpp>

#include <csdp/declarations.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace slvs::inline solvers {
namespace {

// CSDP's op_o keeps a static work array and sdp.c has global timers: one solve at a time.
std::mutex& csdp_mutex() {
  static std::mutex mutex;
  return mutex;
}

// ---- Validation ----------------------------------------------------------------------------

bool is_diagonal(const Eigen::MatrixXd& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (i != j && M(i, j) != 0.0) return false;
  return true;
}

void check_matrix(const Eigen::MatrixXd& M, Eigen::Index size, const std::string& where) {
  if (M.rows() != size || M.cols() != size)
    throw std::invalid_argument("solve_lmi: " + where + " is " + std::to_string(M.rows()) + "x" +
                                std::to_string(M.cols()) + ", expected " + std::to_string(size) +
                                "x" + std::to_string(size));
  if (!M.allFinite())
    throw std::invalid_argument("solve_lmi: " + where + " has non-finite entries");
  if (M != M.transpose()) throw std::invalid_argument("solve_lmi: " + where + " is not symmetric");
}

void validate(const LmiProblem& problem) {
  const Eigen::Index m = problem.c.size();
  if (m < 1) throw std::invalid_argument("solve_lmi: no variables (c is empty)");
  if (!problem.c.allFinite()) throw std::invalid_argument("solve_lmi: c has non-finite entries");
  if (problem.blocks.empty()) throw std::invalid_argument("solve_lmi: no blocks");
  std::vector<bool> used(std::size_t(m), false);
  for (std::size_t b = 0; b < problem.blocks.size(); ++b) {
    const LmiBlock& block = problem.blocks[b];
    const std::string name = "block " + std::to_string(b);
    if (block.F0.rows() < 1) throw std::invalid_argument("solve_lmi: " + name + ", F0 is empty");
    check_matrix(block.F0, block.F0.rows(), name + ", F0");
    if (block.F.size() != std::size_t(m))
      throw std::invalid_argument("solve_lmi: " + name + " has " + std::to_string(block.F.size()) +
                                  " matrices F, expected one per variable (" + std::to_string(m) +
                                  ")");
    for (std::size_t i = 0; i < block.F.size(); ++i) {
      check_matrix(block.F[i], block.F0.rows(), name + ", F[" + std::to_string(i) + "]");
      if (!block.F[i].isZero(0.0)) used[i] = true;
    }
  }
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!used[i])
      throw std::invalid_argument("solve_lmi: variable " + std::to_string(i) +
                                  " appears in no block (every F[" + std::to_string(i) +
                                  "] is zero)");
}

// ---- The problem in CSDP's structures (owned by C++ containers) ------------------------------

// Where LMI block b goes: CSDP block `csdp_block[b]` (1-based); for the merged diagonal block,
// starting at 1-based position `offset[b] + 1`.
struct Layout {
  std::vector<int> csdp_block, offset;
  int diagonal_block = 0;  // CSDP number of the merged diagonal block, 0 when there is none
  int diagonal_size = 0;
  int blocks = 0;
  int n = 0;  // total size
};

Layout make_layout(const LmiProblem& problem) {
  Layout layout;
  std::vector<bool> diagonal;
  for (const LmiBlock& block : problem.blocks)
    diagonal.push_back(is_diagonal(block.F0) &&
                       std::all_of(block.F.begin(), block.F.end(), is_diagonal));
  for (std::size_t b = 0; b < problem.blocks.size(); ++b) {
    const int size = int(problem.blocks[b].F0.rows());
    layout.n += size;
    if (diagonal[b]) {
      layout.csdp_block.push_back(0);  // set below
      layout.offset.push_back(layout.diagonal_size);
      layout.diagonal_size += size;
    } else {
      layout.csdp_block.push_back(++layout.blocks);
      layout.offset.push_back(0);
    }
  }
  if (layout.diagonal_size > 0) {
    layout.diagonal_block = ++layout.blocks;
    for (std::size_t b = 0; b < problem.blocks.size(); ++b)
      if (diagonal[b]) layout.csdp_block[b] = layout.diagonal_block;
  }
  return layout;
}

// One nonzero block of one constraint matrix A_i, with its 1-based entry arrays.
struct ConstraintBlock {
  sparseblock block{};
  std::vector<double> entries{0.0};
  std::vector<int> rows{0}, cols{0};
  void add(int i, int j, double value) {
    entries.push_back(value);
    rows.push_back(i);
    cols.push_back(j);
  }
};

struct CsdpProblem {
  int n = 0, k = 0;
  std::vector<blockrec> C_blocks;  // 1-based
  std::vector<std::vector<double>> C_data;
  blockmatrix C{};
  std::vector<double> a;                      // 1-based
  std::vector<constraintmatrix> constraints;  // 1-based
  std::vector<std::unique_ptr<ConstraintBlock>> pieces;
  std::vector<sparseblock*> byblocks;  // 1-based: first constraint block of each CSDP block
};

// CSDP's sparsity choice (as in easy_sdp): a dense constraint block is handled as dense when it
// has many entries relative to the cost of the block.
int is_sparse(int k, int entries, int size, bool diagonal) {
  if (diagonal) return 1;
  const double dk = k, de = entries, ds = size;
  return (dk * de * de > 0.125 * ds * ds * ds && entries > 5) ? 0 : 1;
}

void build(const LmiProblem& problem, const Layout& layout, CsdpProblem& out) {
  const int k = int(problem.c.size());
  out.n = layout.n;
  out.k = k;
  // C = -F0, block by block.
  out.C_blocks.assign(std::size_t(layout.blocks) + 1, blockrec{});
  out.C_data.assign(std::size_t(layout.blocks) + 1, {});
  for (std::size_t b = 0; b < problem.blocks.size(); ++b) {
    const Eigen::MatrixXd& F0 = problem.blocks[b].F0;
    const int B = layout.csdp_block[b];
    if (B == layout.diagonal_block) {
      auto& data = out.C_data[std::size_t(B)];
      data.resize(std::size_t(layout.diagonal_size) + 1, 0.0);
      for (Eigen::Index p = 0; p < F0.rows(); ++p)
        data[std::size_t(layout.offset[b] + p + 1)] = -F0(p, p);
      out.C_blocks[std::size_t(B)].blockcategory = DIAG;
      out.C_blocks[std::size_t(B)].blocksize = layout.diagonal_size;
    } else {
      // Column-major, like CSDP's Fortran-order dense blocks.
      out.C_data[std::size_t(B)].assign(F0.data(), F0.data() + F0.size());
      for (double& v : out.C_data[std::size_t(B)]) v = -v;
      out.C_blocks[std::size_t(B)].blockcategory = MATRIX;
      out.C_blocks[std::size_t(B)].blocksize = int(F0.rows());
    }
  }
  for (int B = 1; B <= layout.blocks; ++B)
    out.C_blocks[std::size_t(B)].data.vec = out.C_data[std::size_t(B)].data();
  out.C.nblocks = layout.blocks;
  out.C.blocks = out.C_blocks.data();

  out.a.assign(std::size_t(k) + 1, 0.0);
  for (int i = 0; i < k; ++i) out.a[std::size_t(i) + 1] = problem.c(i);

  // A_i = F_i: for each variable, one constraint block per CSDP block where F_i is nonzero,
  // upper-triangle entries sorted by (row, column), linked in increasing block order.
  out.constraints.assign(std::size_t(k) + 1, constraintmatrix{nullptr});
  out.byblocks.assign(std::size_t(layout.blocks) + 1, nullptr);
  std::vector<sparseblock*> last_by_block(std::size_t(layout.blocks) + 1, nullptr);
  for (int i = 0; i < k; ++i) {
    sparseblock* tail = nullptr;
    for (int B = 1; B <= layout.blocks; ++B) {
      auto piece = std::make_unique<ConstraintBlock>();
      const bool diagonal = B == layout.diagonal_block;
      for (std::size_t b = 0; b < problem.blocks.size(); ++b) {
        if (layout.csdp_block[b] != B) continue;
        const Eigen::MatrixXd& F = problem.blocks[b].F[std::size_t(i)];
        const int shift = diagonal ? layout.offset[b] : 0;
        for (int p = 0; p < int(F.rows()); ++p)
          for (int q = p; q < (diagonal ? p + 1 : int(F.cols())); ++q)
            if (F(p, q) != 0.0) piece->add(shift + p + 1, shift + q + 1, F(p, q));
      }
      const int entries = int(piece->entries.size()) - 1;
      if (entries == 0) continue;
      sparseblock& s = piece->block;
      s.entries = piece->entries.data();
      s.iindices = piece->rows.data();
      s.jindices = piece->cols.data();
      s.numentries = entries;
      s.blocknum = B;
      s.blocksize = out.C_blocks[std::size_t(B)].blocksize;
      s.constraintnum = i + 1;
      s.issparse = is_sparse(k, entries, s.blocksize, diagonal);
      (tail ? tail->next : out.constraints[std::size_t(i) + 1].blocks) = &s;
      tail = &s;
      (last_by_block[std::size_t(B)] ? last_by_block[std::size_t(B)]->nextbyblock
                                     : out.byblocks[std::size_t(B)]) = &s;
      last_by_block[std::size_t(B)] = &s;
      out.pieces.push_back(std::move(piece));
    }
  }
}

// ---- What CSDP allocates, freed the way CSDP frees it ----------------------------------------

class CsdpMatrix {
 public:
  enum class Storage { kFull, kPacked };
  CsdpMatrix() = default;
  CsdpMatrix(const blockmatrix& shape, Storage storage) : storage_(storage) {
    if (storage == Storage::kFull)
      alloc_mat(shape, &matrix_);
    else
      alloc_mat_packed(shape, &matrix_);
  }
  CsdpMatrix(const CsdpMatrix&) = delete;
  CsdpMatrix& operator=(const CsdpMatrix&) = delete;
  ~CsdpMatrix() {
    if (!matrix_.blocks) return;
    if (storage_ == Storage::kFull)
      free_mat(matrix_);
    else
      free_mat_packed(matrix_);
  }
  blockmatrix& get() { return matrix_; }
  blockmatrix* receive() { return &matrix_; }  // for CSDP routines that allocate (full storage)

 private:
  blockmatrix matrix_{0, nullptr};
  Storage storage_ = Storage::kFull;
};

struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};

// The fill structure makefill() allocates: a list of sparse blocks.
class FillList {
 public:
  FillList() = default;
  FillList(const FillList&) = delete;
  FillList& operator=(const FillList&) = delete;
  ~FillList() {
    for (sparseblock* p = fill_.blocks; p;) {
      sparseblock* next = p->next;
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      std::free(p);
      p = next;
    }
  }
  constraintmatrix& get() { return fill_; }

 private:
  constraintmatrix fill_{nullptr};
};

// CSDP's defaults (initparams.c, CSDP 6.2.0) with the layer's tolerance and iteration limit.
paramstruc parameters(const SdpOptions& options) {
  paramstruc p{};
  p.axtol = p.atytol = p.objtol = options.tolerance;
  p.pinftol = 1.0e8;
  p.dinftol = 1.0e8;
  p.maxiter = options.max_iterations;
  p.minstepfrac = 0.90;
  p.maxstepfrac = 0.97;
  p.minstepp = 1.0e-8;
  p.minstepd = 1.0e-8;
  p.usexzgap = 1;
  p.tweakgap = 0;
  p.affine = 0;
  p.perturbobj = 1;
  p.fastmode = 0;
  return p;
}

// CSDP's return codes 0..10 (its user guide, "Return Codes").
constexpr const char* kCodeMeaning[] = {"solved",
                                        "primal infeasible (the LMI is unbounded below)",
                                        "dual infeasible (the LMI is infeasible)",
                                        "solved to reduced accuracy",
                                        "maximum iterations reached",
                                        "stuck at the edge of primal feasibility",
                                        "stuck at the edge of dual feasibility",
                                        "lack of progress",
                                        "X, Z or O singular",
                                        "NaN or Inf values encountered",
                                        "stopped by a signal"};
constexpr int kCodes = int(std::size(kCodeMeaning));

SdpStatus status_of(int code) {
  constexpr SdpStatus kFirst[] = {SdpStatus::kSolved, SdpStatus::kPrimalInfeasible,
                                  SdpStatus::kDualInfeasible, SdpStatus::kPartialSuccess};
  return code >= 0 && code < int(std::size(kFirst)) ? kFirst[code] : SdpStatus::kFailed;
}

struct CsdpOutput {
  int code = -1;
  Eigen::VectorXd y;
  double primal_objective = 0.0;
};

// Runs CSDP on the built problem (under the mutex): initsoln, then sdp() with its workspace.
CsdpOutput run_csdp(CsdpProblem& p, const paramstruc& params) {
  const int n = p.n, k = p.k;
  const std::lock_guard<std::mutex> lock(csdp_mutex());
  CsdpMatrix X, Z;
  double* y0 = nullptr;
  initsoln(n, k, p.C, p.a.data(), p.constraints.data(), X.receive(), &y0, Z.receive());
  const std::unique_ptr<double, FreeDeleter> y(y0);

  using Storage = CsdpMatrix::Storage;
  CsdpMatrix work1(p.C, Storage::kFull), work2(p.C, Storage::kFull), work3(p.C, Storage::kFull);
  CsdpMatrix bestx(p.C, Storage::kPacked), bestz(p.C, Storage::kPacked);
  CsdpMatrix cholxinv(p.C, Storage::kPacked), cholzinv(p.C, Storage::kPacked);
  CsdpMatrix Zi(p.C, Storage::kFull), dZ(p.C, Storage::kFull), dX(p.C, Storage::kFull);
  const std::size_t nk = std::size_t(std::max(n, k)) + 1, k1 = std::size_t(k) + 1;
  std::vector<std::vector<double>> workvec(8, std::vector<double>(nk));
  std::vector<double> diagO(nk), besty(k1), rhs(k1), dy(k1), dy1(k1), Fp(k1);
  const std::size_t ldam = std::size_t(k % 2 == 0 ? k + 1 : k);
  std::vector<double> O(ldam * ldam);

  FillList fill;
  makefill(k, p.C, p.constraints.data(), &fill.get(), work1.get(), 0);

  CsdpOutput out;
  double pobj = 0.0, dobj = 0.0;
  out.code =
      sdp(n, k, p.C, p.a.data(), 0.0, p.constraints.data(), p.byblocks.data(), fill.get(), X.get(),
          y.get(), Z.get(), cholxinv.get(), cholzinv.get(), &pobj, &dobj, work1.get(), work2.get(),
          work3.get(), workvec[0].data(), workvec[1].data(), workvec[2].data(), workvec[3].data(),
          workvec[4].data(), workvec[5].data(), workvec[6].data(), workvec[7].data(), diagO.data(),
          bestx.get(), besty.data(), bestz.get(), Zi.get(), O.data(), rhs.data(), dZ.get(),
          dX.get(), dy.data(), dy1.data(), Fp.data(), 0, params);
  out.y = Eigen::Map<const Eigen::VectorXd>(y.get() + 1, k);
  out.primal_objective = pobj;
  return out;
}

double smallest_eigenvalue(const LmiProblem& problem, const Eigen::VectorXd& y) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const LmiBlock& block : problem.blocks) {
    Eigen::MatrixXd F = block.F0;
    for (std::size_t i = 0; i < block.F.size(); ++i) F += y(Eigen::Index(i)) * block.F[i];
    smallest =
        std::min(smallest, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(F, Eigen::EigenvaluesOnly)
                               .eigenvalues()
                               .minCoeff());
  }
  return smallest;
}

}  // namespace

const char* to_string(SdpStatus status) {
  constexpr const char* kNames[] = {"solved", "primal infeasible", "dual infeasible",
                                    "partial success", "failed"};
  const auto i = std::size_t(status);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

SdpResult solve_lmi(const LmiProblem& problem, const SdpOptions& options) {
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance))
    throw std::invalid_argument("solve_lmi: options.tolerance must be positive and finite");
  if (options.max_iterations < 1)
    throw std::invalid_argument("solve_lmi: options.max_iterations must be positive");
  validate(problem);
  CsdpProblem csdp;
  build(problem, make_layout(problem), csdp);
  const CsdpOutput run = run_csdp(csdp, parameters(options));

  SdpResult result;
  result.csdp_code = run.code;
  result.status = status_of(run.code);
  result.y = run.y;
  result.objective = problem.c.dot(run.y);
  result.bound = run.primal_objective;
  result.min_eigenvalue = smallest_eigenvalue(problem, run.y);
  result.detail = "CSDP " + std::to_string(run.code) + ": " +
                  (run.code >= 0 && run.code < kCodes ? kCodeMeaning[run.code] : "unknown code");
  return result;
}

}  // namespace slvs::inline solvers
