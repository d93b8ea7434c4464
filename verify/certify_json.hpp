// The parts of certificate.json that every kind of certificate shares (docs/certify.md section
// 6): numbers as JSON (doubles with 17 significant digits when dumped), boxes, partition trees,
// and the result of certify(). A certificate holds nothing that depends on the machine: with a
// work budget (CertifyOptions::work_budget) it is a function of the inputs alone; the run's
// seconds and thread count go to run_record (run.json).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <slvs/verify/certify.hpp>

namespace slvs::inline verify::certificate_parts {

using json = nlohmann::ordered_json;

json vec(const Eigen::VectorXd& v);
json mat(const Eigen::MatrixXd& M);
json box(const Box& b);
// {root, tree (preorder: a leaf is its verdict, an internal node [dim, value]), boxes}.
json tree(const PartitionTree& t);
// format, verdict, detail.
void put_head(json& out, const CertifyResult& r);
// level, eps, initial_level, falsification_bound, counterexamples, equilibrium, shell, local,
// stats (work counts only).
void put_result(json& out, const CertifyResult& r);
// The run: seconds per phase, threads (not part of the certificate).
json run_record(const CertifyResult& r, double seconds);

}  // namespace slvs::inline verify::certificate_parts
