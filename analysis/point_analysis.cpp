#include <slvs/analysis/point_analysis.hpp>

#include <slvs/scenario/scenario_toml.hpp>
#include <slvs/servo/trajectory_io.hpp>

namespace slvs::inline analysis {

std::string range_text(const ParamRange& r) {
  std::string s = r.key;
  s += '=';
  s += format_number(r.lo);
  s += ':';
  s += format_number(r.hi);
  if (r.count > 0) {
    s += ':';
    s += std::to_string(r.count);
  }
  return s;
}

std::string ranges_text(const std::vector<ParamRange>& ranges) {
  std::string s;
  for (const ParamRange& r : ranges) s += (s.empty() ? "" : " ") + range_text(r);
  return s;
}

Manifest point_manifest(const std::string& command, const Scenario& base, Manifest entries,
                        const std::vector<std::string>& columns, std::size_t points) {
  Manifest m{{"command", command}, {"format", "1"}, {"scenario", scenario_to_toml(base)}};
  for (auto& entry : entries) m.push_back(std::move(entry));
  std::string joined;
  for (const std::string& c : columns) {
    if (!joined.empty()) joined += ',';
    joined += c;
  }
  m.emplace_back("columns", joined);
  m.emplace_back("points", std::to_string(points));
  return m;
}

}  // namespace slvs::inline analysis
