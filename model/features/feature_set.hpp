// One interface for every laser feature set: s(x~) from the measured normalised image points of
// the spots (one per laser, in laser order), and its Jacobian ds/dx~ (dim x 2N). The interaction
// matrix of s then follows by the chain rule through each spot's image interaction matrix
// (see model/interaction.hpp).
#pragma once

#include <variant>

#include <slvs/model/features/area_angles.hpp>
#include <slvs/model/features/decoupled.hpp>
#include <slvs/model/features/plane3d.hpp>
#include <slvs/model/features/points.hpp>
#include <slvs/model/features/points_combination.hpp>
#include <slvs/model/features/robust.hpp>

namespace slvs::inline model {

using LaserFeatureSet = std::variant<Plane3dFeatures, PointFeatures, PointsCombinationFeatures,
                                     AreaAnglesFeatures, DecoupledFeatures, RobustFeatures>;

template <class S>
VecX<S> feature_value(const LaserFeatureSet& set, const ImagePoints<S>& p) {
  return std::visit([&](const auto& f) { return f.template value<S>(p); }, set);
}

template <class S>
MatX<S> feature_jacobian(const LaserFeatureSet& set, const ImagePoints<S>& p) {
  return std::visit([&](const auto& f) { return f.template jacobian<S>(p); }, set);
}

inline int feature_dimension(const LaserFeatureSet& set, std::size_t spots) {
  return std::visit([&](const auto& f) { return f.dimension(spots); }, set);
}

inline std::vector<std::string> feature_component_names(const LaserFeatureSet& set,
                                                        std::size_t spots) {
  return std::visit([&](const auto& f) { return f.component_names(spots); }, set);
}

inline const char* feature_set_name(const LaserFeatureSet& set) {
  return std::visit([](const auto& f) { return f.name(); }, set);
}

// Fixes the set's reference data from the desired image points (area_angles: a*).
inline void set_feature_reference(LaserFeatureSet& set, const ImagePoints<double>& desired) {
  if (auto* f = std::get_if<AreaAnglesFeatures>(&set))
    f->reference_area = AreaAnglesFeatures::area(desired);
}

}  // namespace slvs::inline model
