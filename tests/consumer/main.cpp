// Uses the installed library: parses the embedded default scenario and checks that it converges;
// solves a one-line LMI, so that slvs::solvers' link to CSDP (libsdp) is exercised too.
#include <cmath>
#include <cstdio>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>
#include <slvs/solvers/sdp.hpp>

int main() {
  const slvs::Scenario scenario = slvs::parse_scenario(slvs::default_scenario_toml());
  const slvs::SimulationResult result = slvs::simulate(slvs::build_servo_system(scenario));
  std::printf("consumer: %s after %.3f s\n", slvs::to_string(result.summary.reason),
              result.summary.t_final);
  // min t s.t. t - 2 >= 0.
  slvs::LmiProblem lmi;
  lmi.c = Eigen::VectorXd::Ones(1);
  lmi.blocks.push_back({Eigen::MatrixXd::Constant(1, 1, -2.0), {Eigen::MatrixXd::Ones(1, 1)}});
  const slvs::SdpResult sdp = slvs::solve_lmi(lmi);
  std::printf("consumer: LMI %s, t = %.6f\n", sdp.detail.c_str(), sdp.y(0));
  const bool sdp_ok = sdp.status == slvs::SdpStatus::kSolved && std::abs(sdp.y(0) - 2.0) < 1e-6;
  return result.summary.converged && sdp_ok ? 0 : 1;
}
