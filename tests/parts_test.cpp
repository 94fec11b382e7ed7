#include "sq/fit/parts.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "sq/fit/fit.h"

namespace sq::parts_test {
namespace {

// The surface of the union of two boxes (an upright post on a wide base, like a T lying down):
// samples of each box's surface that lie outside the other box.
PointCloud TwoBoxUnion(const Superquadric& a, const Superquadric& b) {
  PointCloud cloud;
  for (const auto& p : SampleSurfaceUniform(a, 1500, 3))
    if (InsideOutside(b, p) > 1.0) cloud.points.push_back(p);
  for (const auto& p : SampleSurfaceUniform(b, 1500, 4))
    if (InsideOutside(a, p) > 1.0) cloud.points.push_back(p);
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  return cloud;
}

TEST(Parts, SplitsAnLShapeIntoItsTwoBoxesAndKeepsOneBoxWhole) {
  Superquadric base, post;
  base.size = Vector3d(0.08, 0.03, 0.015);
  base.epsilon = Eigen::Vector2d(0.1, 0.1);
  post.size = Vector3d(0.015, 0.03, 0.06);
  post.epsilon = Eigen::Vector2d(0.1, 0.1);
  post.center = Vector3d(-0.065, 0.0, 0.075);  // standing on the base's end
  const PointCloud cloud = TwoBoxUnion(base, post);

  PartFitter fitter;
  {
    FitOptions o;
    o.sampling.max_points = 400;
    fitter = PartFitterFor(o);  // outlives `o`: the fitter holds its own copy
  }
  auto result = FitParts(cloud, fitter);
  ASSERT_TRUE(result.ok()) << result.status().message();
  ASSERT_EQ(result->parts.size(), 2u) << "leaves " << result->leaves << " merges " << result->merges;
  // Each true box is matched by the part nearest its centre: sorted sizes within 3 mm.
  auto sorted = [](Vector3d v) {
    std::sort(v.data(), v.data() + 3);
    return v;
  };
  for (const Superquadric* truth : {&base, &post}) {
    const SuperquadricPart* nearest = &result->parts[0];
    for (const auto& p : result->parts)
      if ((p.model.center - truth->center).norm() < (nearest->model.center - truth->center).norm()) nearest = &p;
    EXPECT_LT((nearest->model.center - truth->center).norm(), 0.004);
    EXPECT_LT((sorted(nearest->model.size) - sorted(truth->size)).cwiseAbs().maxCoeff(), 0.003);
  }

  // One box alone must come back as one part (the merge undoes the splits).
  PointCloud single;
  single.points = SampleSurfaceUniform(base, 2000, 9);
  auto one = FitParts(single, fitter);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->parts.size(), 1u) << "leaves " << one->leaves << " merges " << one->merges;
}

TEST(Parts, RejectsBadOptions) {
  PointCloud c;
  c.points.assign(20, Vector3d::Zero());
  PartsOptions o;
  o.max_depth = 9;
  EXPECT_EQ(FitParts(c, nullptr, o).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace sq::parts_test
