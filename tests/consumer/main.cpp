// Uses the installed library: parses the embedded default scenario and checks that it converges.
#include <cstdio>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/simulate.hpp>

int main() {
  const slvs::Scenario scenario = slvs::parse_scenario(slvs::default_scenario_toml());
  const slvs::SimulationResult result = slvs::simulate(slvs::build_servo_system(scenario));
  std::printf("consumer: %s after %.3f s\n", slvs::to_string(result.summary.reason),
              result.summary.t_final);
  return result.summary.converged ? 0 : 1;
}
