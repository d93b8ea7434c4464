// JSON documents written by the slvs command-line tool (docs/cli.md): summary.json of a
// simulation and the `slvs features` report. Non-finite numbers become null; counts stay
// integers.
#pragma once

#include <nlohmann/json.hpp>

#include <slvs/servo/simulate.hpp>

namespace slvs::cli {

// A number, or null when not finite.
nlohmann::ordered_json json_number(double value);
// [x0, x1, ...] of an Eigen vector.
nlohmann::ordered_json json_vector(const Eigen::VectorXd& v);
// Row arrays [[row 0], [row 1], ...].
nlohmann::ordered_json json_rows(const Eigen::MatrixXd& m);

// summary.json: the outcome of a run and what was run.
nlohmann::ordered_json summary_json(const ServoSystem& system, const SimulationResult& result,
                                    PlantKind plant);

// `slvs features`: features, error, interaction matrices and spots at one evaluated pose.
nlohmann::ordered_json features_json(const ServoSystem& system, const Pose<double>& pose,
                                     const Evaluation& evaluation);

}  // namespace slvs::cli
