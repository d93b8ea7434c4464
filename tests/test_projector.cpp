// Projector model (coded/projector.hpp) and triangulation (coded/triangulate.hpp): round trips of
// pixels and rays, pose composition, plane and ray triangulation against the exact surface point
// of the renderer's ground truth, the depth Jacobian, and every failure cause.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <slvs/coded/pattern_render.hpp>
#include <slvs/coded/projector.hpp>
#include <slvs/coded/triangulate.hpp>

#include "coded_builders.hpp"

#include <unsupported/Eigen/AutoDiff>  // after Eigen/Core

namespace slvs {
namespace {

using slvs::testing::invalid_argument_of;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PinholeCamera<double> small_camera(double k1 = 0.0, double k2 = 0.0) {
  return {300.0, 300.0, 128.0, 64.0, k1, k2, 256, 128};
}

PinholeCamera<double> small_projector_lens(double k1 = 0.0, double k2 = 0.0) {
  return {280.0, 280.0, 128.0, 64.0, k1, k2, 256, 128};
}

// Baseline along x and y, so that both u_p and v_p planes cut the camera rays well.
Projector<double> default_projector(double k1 = 0.0, double k2 = 0.0) {
  return aimed_projector(small_projector_lens(k1, k2), Eigen::Vector3d(0.2, 0.12, 0.0),
                         Eigen::Vector3d(0.0, 0.0, 1.0));
}

Pose<double> default_world_from_camera() {
  return pose_from_position_rotation_deg<double>(Eigen::Vector3d(0.1, -0.05, 0.3),
                                                 Eigen::Vector3d(5.0, -8.0, 20.0));
}

// A scene whose surface is given in the camera frame (stored in the world).
PatternScene scene_with(const Surface<double>& surface_c, const Projector<double>& projector,
                        const PinholeCamera<double>& camera = small_camera()) {
  PatternScene s;
  s.camera = camera;
  s.projector = projector;
  s.world_from_camera = default_world_from_camera();
  s.surface_world = pulled_back(surface_c, s.world_from_camera.inverse());
  return s;
}

Surface<double> tilted_plane() {
  return plane_through<double>(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0.1, -0.2, -1.0));
}
Surface<double> ball() {
  return sphere<double>(Eigen::Vector3d(0, 0, 1.0), 0.25);
}
Surface<double> upright_cylinder() {
  return elliptic_cylinder<double>(Eigen::Vector3d(0.02, 0, 1.0), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitX(), 0.2, 0.2);
}

PatternRenderOptions truth_only() {
  PatternRenderOptions o;
  o.supersampling = 1;
  return o;
}

// ---- Projector ----

TEST(Projector, ProjectOfItsRayGivesThePixelBack) {
  for (const double k1 : {0.0, -0.15}) {
    const Projector<double> projector = default_projector(k1, k1 == 0.0 ? 0.0 : 0.05);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 256.0), v(0.0, 128.0), mu(0.3, 3.0);
    double worst = 0.0, worst_unit = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector2d px(u(rng), v(rng));
      const Ray<double> ray = projector.ray(px);
      worst_unit = std::max(worst_unit, std::abs(ray.direction.norm() - 1.0));
      EXPECT_LT((ray.origin - projector.centre()).norm(), 1e-15);
      const Eigen::Vector3d X = ray.at(mu(rng));
      ASSERT_TRUE(projector.in_front(X));
      worst = std::max(worst, (projector.project(X) - px).norm());
    }
    EXPECT_LT(worst, 1e-9) << "k1 = " << k1;
    EXPECT_LT(worst_unit, 1e-14);
  }
}

TEST(Projector, DistortionBendsTheRays) {
  // The same pixel near a corner, with and without k1: the rays differ by more than 1 px worth.
  const Projector<double> plain = default_projector();
  const Projector<double> bent = default_projector(-0.15, 0.05);
  const Eigen::Vector2d corner(5.0, 5.0);
  const Eigen::Vector3d X = bent.ray(corner).at(1.0);
  EXPECT_GT((plain.project(X) - corner).norm(), 1.0);
  EXPECT_LT((bent.project(X) - corner).norm(), 1e-9);
}

TEST(Projector, PosesCompose) {
  const Pose<double> world_from_camera = default_world_from_camera();
  const Pose<double> world_from_projector = pose_from_position_rotation_deg<double>(
      Eigen::Vector3d(0.4, 0.2, -0.1), Eigen::Vector3d(-3.0, 12.0, 4.0));
  const Projector<double> projector =
      projector_in_camera(small_projector_lens(), world_from_camera, world_from_projector);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> c(-2.0, 2.0);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d Xw(c(rng), c(rng), c(rng));
    const Eigen::Vector3d Xc = world_from_camera.inverse().transform(Xw);
    const Eigen::Vector3d Xp = world_from_projector.inverse().transform(Xw);
    EXPECT_LT((projector.to_projector(Xc) - Xp).norm(), 1e-12);
    EXPECT_LT((projector.to_camera(Xp) - Xc).norm(), 1e-12);
  }
  // The centre is the projector's origin seen from the camera.
  EXPECT_LT(
      (projector.centre() - world_from_camera.inverse().transform(world_from_projector.p)).norm(),
      1e-12);
  // A point on the optical axis projects to (u0, v0).
  const Eigen::Vector3d on_axis = projector.to_camera(Eigen::Vector3d(0, 0, 1.7));
  EXPECT_LT((projector.project(on_axis) - Eigen::Vector2d(128.0, 64.0)).norm(), 1e-9);
  EXPECT_FALSE(projector.in_front(projector.to_camera(Eigen::Vector3d(0, 0, -0.5))));
  // Pixel convention: column 0 covers [0, 1), the last column ends before width.
  EXPECT_TRUE(projector.in_image(Eigen::Vector2d(0.0, 0.0)));
  EXPECT_FALSE(projector.in_image(Eigen::Vector2d(256.0, 3.0)));
  EXPECT_FALSE(projector.in_image(Eigen::Vector2d(-1e-9, 3.0)));
}

// ---- Triangulation against the exact surface ----

struct TriangulationCase {
  const char* name;
  Surface<double> surface;
  double projector_k1, projector_k2, camera_k1;
};

std::vector<TriangulationCase> triangulation_cases() {
  return {{"plane", tilted_plane(), 0.0, 0.0, 0.0},
          {"sphere", ball(), 0.0, 0.0, 0.0},
          {"cylinder", upright_cylinder(), 0.0, 0.0, 0.0},
          {"plane, distortion", tilted_plane(), -0.12, 0.03, 0.04},
          {"sphere, distortion", ball(), -0.12, 0.03, 0.04},
          {"cylinder, distortion", upright_cylinder(), 0.1, -0.02, -0.04}};
}

TEST(Triangulate, TrueCoordinatesGiveTheExactSurfacePoint) {
  for (const TriangulationCase& c : triangulation_cases()) {
    const PatternScene scene = scene_with(
        c.surface, default_projector(c.projector_k1, c.projector_k2), small_camera(c.camera_k1));
    const PatternRenderer renderer(scene, truth_only());
    const PatternTruth& t = renderer.truth();
    ASSERT_GT(t.lit_pixels, 2000) << c.name;
    double worst_u = 0.0, worst_v = 0.0, worst_ray = 0.0, worst_gap = 0.0;
    int tested = 0;
    for (int j = 0; j < t.u.rows; ++j)
      for (int i = 0; i < t.u.cols; i += 3) {  // every third column: still > 600 points
        const double u = t.u.at<double>(j, i), v = t.v.at<double>(j, i);
        if (std::isnan(u)) continue;
        const cv::Vec3d p = t.point.at<cv::Vec3d>(j, i);
        const Eigen::Vector3d truth(p[0], p[1], p[2]);
        const Eigen::Vector2d centre(i + 0.5, j + 0.5);
        const Triangulation<double> a =
            triangulate_column(scene.camera, scene.projector, centre, u);
        const Triangulation<double> b = triangulate_row(scene.camera, scene.projector, centre, v);
        const Triangulation<double> r =
            triangulate_rays(scene.camera, scene.projector, centre, Eigen::Vector2d(u, v));
        ASSERT_TRUE(a.ok()) << c.name << " " << to_string(a.status);
        ASSERT_TRUE(b.ok()) << c.name << " " << to_string(b.status);
        ASSERT_TRUE(r.ok()) << c.name << " " << to_string(r.status);
        worst_u = std::max(worst_u, (a.point - truth).norm());
        worst_v = std::max(worst_v, (b.point - truth).norm());
        worst_ray = std::max(worst_ray, (r.point - truth).norm());
        worst_gap = std::max(worst_gap, r.gap);
        // The other coordinate found by the column triangulation is the true v_p.
        EXPECT_NEAR(a.projector_px.y(), v, 1e-6) << c.name;
        ++tested;
      }
    EXPECT_GT(tested, 600) << c.name;
    EXPECT_LT(worst_u, 1e-9) << c.name;
    EXPECT_LT(worst_v, 1e-9) << c.name;
    EXPECT_LT(worst_ray, 1e-9) << c.name;
    EXPECT_LT(worst_gap, 1e-9) << c.name;
  }
}

TEST(Triangulate, WrongCoordinatesMissTheSurface) {
  // The same check fails when the coordinate is off by a tenth of a pixel (the test can fail).
  const PatternScene scene = scene_with(tilted_plane(), default_projector());
  const PatternRenderer renderer(scene, truth_only());
  const PatternTruth& t = renderer.truth();
  const int i = 128, j = 64;
  const double u = t.u.at<double>(j, i), v = t.v.at<double>(j, i);
  ASSERT_FALSE(std::isnan(u));
  const cv::Vec3d p = t.point.at<cv::Vec3d>(j, i);
  const Eigen::Vector3d truth(p[0], p[1], p[2]);
  const Eigen::Vector2d centre(i + 0.5, j + 0.5);
  EXPECT_GT(
      (triangulate_column(scene.camera, scene.projector, centre, u + 0.1).point - truth).norm(),
      1e-5);
  const Triangulation<double> r =
      triangulate_rays(scene.camera, scene.projector, centre, Eigen::Vector2d(u + 0.5, v - 0.5));
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r.gap, 1e-4);
  // The point is the midpoint of the common perpendicular: gap / 2 from either ray.
  auto distance_to = [&](const Ray<double>& ray) {
    const Eigen::Vector3d w = r.point - ray.origin;
    return (w - ray.direction * ray.direction.dot(w)).norm();
  };
  const Ray<double> light = scene.projector.ray(Eigen::Vector2d(u + 0.5, v - 0.5));
  EXPECT_NEAR(distance_to(camera_ray(scene.camera, centre)), r.gap / 2, 1e-12);
  EXPECT_NEAR(distance_to(light), r.gap / 2, 1e-12);
}

TEST(Triangulate, DepthJacobianPredictsTheErrorOfOnePixel) {
  for (const double k1 : {0.0, -0.12}) {
    const PatternScene scene = scene_with(tilted_plane(), default_projector(k1, 0.0));
    const PatternRenderer renderer(scene, truth_only());
    const PatternTruth& t = renderer.truth();
    int tested = 0;
    double worst_first_order = 0.0, worst_tenth = 0.0, worst_central = 0.0;
    for (int j = 10; j < 128; j += 27)
      for (int i = 10; i < 256; i += 37) {
        const double u = t.u.at<double>(j, i);
        if (std::isnan(u) || u < 2.0 || u > 254.0) continue;
        const Eigen::Vector2d centre(i + 0.5, j + 0.5);
        const auto at = [&](double value) {
          return triangulate_column(scene.camera, scene.projector, centre, value);
        };
        const Triangulation<double> r = at(u);
        ASSERT_TRUE(r.ok());
        const double J = r.depth_per_pixel;
        // One pixel of error: the first-order prediction, within 3 %: the second-order term is
        // about 1 / disparity relative, and the disparity here is about f b / Z ~ 65 px. A tenth
        // of a pixel: ten times closer (the remainder is quadratic).
        const double dz = at(u + 1.0).point.z() - r.point.z();
        worst_first_order = std::max(worst_first_order, std::abs(dz - J) / std::abs(J));
        const double dz_tenth = at(u + 0.1).point.z() - r.point.z();
        worst_tenth = std::max(worst_tenth, std::abs(dz_tenth - 0.1 * J) / std::abs(0.1 * J));
        // A central difference of 1e-3 px: 1e-6 relative.
        const double central = (at(u + 1e-3).point.z() - at(u - 1e-3).point.z()) / 2e-3;
        worst_central = std::max(worst_central, std::abs(central - J) / std::abs(J));
        EXPECT_LT((r.point_per_pixel - (at(u + 1e-3).point - at(u - 1e-3).point) / 2e-3).norm(),
                  1e-6 * r.point_per_pixel.norm());
        ++tested;
      }
    EXPECT_GT(tested, 10);
    EXPECT_LT(worst_first_order, 0.03) << "k1 = " << k1;
    EXPECT_LT(worst_tenth, 0.003) << "k1 = " << k1;
    EXPECT_LT(worst_central, 1e-6) << "k1 = " << k1;
  }
}

TEST(Triangulate, AutodiffThroughTheTemplateGivesTheJacobian) {
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
  for (const double k1 : {0.0, -0.12}) {
    const PatternScene scene = scene_with(tilted_plane(), default_projector(k1, 0.02));
    const Eigen::Vector2d centre(100.5, 40.5);
    const PatternRenderer renderer(scene, truth_only());
    const double u = renderer.truth().u.at<double>(40, 100);
    ASSERT_FALSE(std::isnan(u));
    const Triangulation<double> r = triangulate_column(scene.camera, scene.projector, centre, u);
    const Dual u_dual(u, Eigen::Matrix<double, 1, 1>::Ones());
    const Triangulation<Dual> d = triangulate_column(
        scene.camera.cast<Dual>(), scene.projector.cast<Dual>(), cast_to<Dual>(centre), u_dual);
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(d.point.z().value(), r.point.z(), 1e-12);
    EXPECT_NEAR(d.point.z().derivatives()[0], r.depth_per_pixel,
                1e-9 * std::abs(r.depth_per_pixel));
  }
}

// ---- Failure causes ----

TEST(Triangulate, EveryFailureHasItsCause) {
  using Status = TriangulationStatus;
  const Projector<double> projector = default_projector();
  const PinholeCamera<double> camera = small_camera();
  const Eigen::Vector2d centre(128.5, 64.5);
  const Ray<double> axis{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};

  // An undecoded pixel.
  EXPECT_EQ(triangulate_column(camera, projector, centre, kNaN).status, Status::kNotFinite);
  EXPECT_EQ(triangulate_rays(camera, projector, centre, Eigen::Vector2d(kNaN, 3.0)).status,
            Status::kNotFinite);

  // A ray lying in the plane of its own column: the projector's ray itself.
  const Ray<double> light = projector.ray(Eigen::Vector2d(100.5, 50.5));
  EXPECT_EQ(triangulate_plane(light, projector, ProjectorAxis::kU, 100.5).status,
            Status::kParallel);
  EXPECT_EQ(triangulate_rays(light, projector, Eigen::Vector2d(100.5, 50.5)).status,
            Status::kParallel);

  // Behind the camera: a projector-frame point ahead of the projector, behind the camera; the
  // camera ray pointing away from it.
  const Eigen::Vector3d ahead = projector.to_camera(Eigen::Vector3d(0.05, 0.02, 0.6));
  const Ray<double> away{Eigen::Vector3d::Zero(), (-ahead).normalized()};
  const Eigen::Vector2d ahead_px = projector.project(ahead);
  ASSERT_TRUE(projector.in_image(ahead_px));
  EXPECT_EQ(triangulate_plane(away, projector, ProjectorAxis::kU, ahead_px.x()).status,
            Status::kBehindCamera);
  EXPECT_EQ(triangulate_rays(away, projector, ahead_px).status, Status::kBehindCamera);
  // The same point through the camera ray that does see it: ok.
  const Ray<double> towards{Eigen::Vector3d::Zero(), ahead.normalized()};
  EXPECT_EQ(triangulate_plane(towards, projector, ProjectorAxis::kU, ahead_px.x()).status,
            Status::kOk);

  // Behind the projector: a point with Z_p < 0 that the camera ray (from elsewhere) passes
  // through; the column / pixel of its mirror image through the projector centre.
  const Eigen::Vector3d behind = projector.to_camera(Eigen::Vector3d(0.1, 0.0, -0.3));
  const Eigen::Vector2d mirror_px = projector.project(projector.to_camera({-0.1, 0.0, 0.3}));
  ASSERT_TRUE(projector.in_image(mirror_px));
  const Eigen::Vector3d origin = behind + Eigen::Vector3d(0.0, -0.3, -0.2);
  const Ray<double> through{origin, (behind - origin).normalized()};
  EXPECT_EQ(triangulate_plane(through, projector, ProjectorAxis::kU, mirror_px.x()).status,
            Status::kBehindProjector);
  EXPECT_EQ(triangulate_rays(through, projector, mirror_px).status, Status::kBehindProjector);

  // Outside the projector: the point's v_p is below the image.
  const Eigen::Vector3d low = projector.to_camera(Eigen::Vector3d(0.0, 0.5, 1.0));
  const Eigen::Vector2d low_px = projector.project(low);
  ASSERT_GT(low_px.y(), 128.0);
  const Ray<double> to_low{Eigen::Vector3d::Zero(), low.normalized()};
  EXPECT_EQ(triangulate_plane(to_low, projector, ProjectorAxis::kU, low_px.x()).status,
            Status::kOutsideProjector);
  EXPECT_EQ(triangulate_rays(to_low, projector, low_px).status, Status::kOutsideProjector);

  // A failure leaves no NaN: point zero, the cause stated.
  const Triangulation<double> f = triangulate_rays(to_low, projector, low_px);
  EXPECT_TRUE(f.point.allFinite());
  EXPECT_EQ(std::string(to_string(f.status)), "outside_projector");

  // The central camera ray does triangulate.
  EXPECT_EQ(triangulate_plane(axis, projector, ProjectorAxis::kU, 128.0).status, Status::kOk);
}

}  // namespace
}  // namespace slvs
