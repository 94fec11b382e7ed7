#include "sq/render/render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "render_png.h"

namespace sq {
namespace {

struct Canvas {
  cv::Mat image;
  std::vector<float> depth;  // per pixel, the nearest depth drawn so far
  PinholeCamera camera;

  bool ToPixel(const Vector3d& p, cv::Point2d* px, double* depth_m) const {
    return camera.Project(p, &px->x, &px->y, depth_m);
  }

  // Flat-shaded triangle with a z-buffer; depth is interpolated as 1/z (perspective-correct).
  // depth_test false: drawn over everything (a veil), no depth write.
  void Triangle(const Vector3d& a, const Vector3d& b, const Vector3d& c, const cv::Vec3b& colour, double alpha = 1.0,
                bool depth_test = true) {
    cv::Point2d pa, pb, pc;
    double za, zb, zc;
    if (!ToPixel(a, &pa, &za) || !ToPixel(b, &pb, &zb) || !ToPixel(c, &pc, &zc)) return;
    const Vector3d n = (b - a).cross(c - a);
    if (n.norm() == 0.0) return;
    // Headlight: one direction for the whole picture, so that flat faces shade evenly.
    const Vector3d light = camera.world_from_camera.linear().col(2);
    const double shade = 0.35 + 0.65 * std::abs(n.normalized().dot(light));
    const double area = (pb.x - pa.x) * (pc.y - pa.y) - (pb.y - pa.y) * (pc.x - pa.x);
    if (std::abs(area) < 1e-12) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({pa.x, pb.x, pc.x}))));
    const int x1 = std::min(image.cols - 1, static_cast<int>(std::ceil(std::max({pa.x, pb.x, pc.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({pa.y, pb.y, pc.y}))));
    const int y1 = std::min(image.rows - 1, static_cast<int>(std::ceil(std::max({pa.y, pb.y, pc.y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((pb.x - px) * (pc.y - py) - (pb.y - py) * (pc.x - px)) / area;
        const double w1 = ((pc.x - px) * (pa.y - py) - (pc.y - py) * (pa.x - px)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = 1.0 / (w0 / za + w1 / zb + w2 / zc);
        float& zbuf = depth[std::size_t(y) * image.cols + x];
        if (depth_test && z >= zbuf) continue;
        if (depth_test && alpha >= 1.0) zbuf = static_cast<float>(z);
        cv::Vec3b& pix = image.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) pix[k] = cv::saturate_cast<uchar>(alpha * colour[k] * shade + (1 - alpha) * pix[k]);
      }
  }

  void Mesh(const TriangleMesh& m, const cv::Vec3b& colour, double alpha = 1.0, bool depth_test = true) {
    for (const auto& t : m.triangles)
      Triangle(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]], colour, alpha, depth_test);
  }

  void Line(const Vector3d& a, const Vector3d& b, const cv::Scalar& colour, int thickness) {
    cv::Point2d pa, pb;
    double za, zb;
    if (!ToPixel(a, &pa, &za) || !ToPixel(b, &pb, &zb)) return;
    cv::line(image, pa, pb, colour, thickness, cv::LINE_AA);
  }
};

const cv::Vec3b kModelColour(60, 150, 245), kHandColour(90, 200, 90), kOtherHandColour(170, 190, 170),
    kTableColour(150, 150, 150);  // BGR

// A box and a word per kind of thing drawn, top left.
void DrawLegend(const RenderInput& in, cv::Mat* image) {
  std::vector<std::pair<std::string, cv::Scalar>> rows;
  auto bgr = [](const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); };
  if (!in.cloud.points.empty()) {
    // The cloud's mean colour when it has colours, else the dots' dark blue.
    cv::Scalar mean(120, 40, 20);
    if (in.cloud.has_rgb()) {
      double sum[3] = {0, 0, 0};
      for (const std::uint32_t c : in.cloud.rgb)
        for (int k = 0; k < 3; ++k) sum[k] += (c >> (8 * k)) & 0xFF;
      for (int k = 0; k < 3; ++k) mean[k] = sum[k] / in.cloud.rgb.size();
    }
    rows.push_back({"cloud", mean});
  }
  if (in.fit || !in.fit_parts.empty()) rows.push_back({"model", bgr(kModelColour)});
  if (!in.hands.empty()) rows.push_back({"hand (chosen)", bgr(kHandColour)});
  if (in.hands.size() > 1) rows.push_back({"other hands", bgr(kOtherHandColour)});
  if (in.table) rows.push_back({"table", cv::Scalar(200, 200, 200)});
  if (in.truth) rows.push_back({"true shape", cv::Scalar(120, 120, 120)});
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int y = 10 + 22 * static_cast<int>(i);
    cv::rectangle(*image, cv::Rect(10, y, 16, 16), rows[i].second, cv::FILLED);
    cv::rectangle(*image, cv::Rect(10, y, 16, 16), cv::Scalar(60, 60, 60), 1);
    cv::putText(*image, rows[i].first, {32, y + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 40), 1,
                cv::LINE_AA);
  }
}

}  // namespace

Expected<std::string> RenderPng(const RenderInput& in, const RenderOptions& o) {
  if (o.width_px < 64 || o.height_px < 64 || o.width_px > 4096 || o.height_px > 4096)
    return InvalidArgument("image size must be within 64..4096 pixels");
  if (!(o.focal_px > 0.0) || o.point_radius_px < 1) return InvalidArgument("focal length and point radius must be > 0");
  // What is drawn decides the default target.
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  auto grow = [&](const Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& p : in.cloud.points)
    if (p.allFinite()) grow(p);
  if (in.fit) grow(in.fit->center);
  for (const auto& part : in.fit_parts) grow(part.center);
  if (lo.x() > hi.x()) {
    if (in.truth)
      for (const auto& v : in.truth->vertices) grow(v);
    for (const auto& h : in.hands) grow(h.position);
  }
  if (lo.x() > hi.x()) return InvalidArgument("nothing to draw");
  const Vector3d target = o.target.value_or(0.5 * (lo + hi));
  Vector3d towards_eye = Vector3d(-0.6, -0.55, 0.58).normalized();
  if (o.sensor && (*o.sensor - target).norm() > 1e-6) towards_eye = (*o.sensor - target).normalized();
  const Vector3d eye = o.eye.value_or(target + 0.45 * towards_eye);
  PinholeCamera intrinsics;
  intrinsics.width = o.width_px;
  intrinsics.height = o.height_px;
  intrinsics.fx = intrinsics.fy = o.focal_px;
  intrinsics.cx = o.width_px / 2.0;
  intrinsics.cy = o.height_px / 2.0;
  Canvas canvas;
  canvas.camera = PinholeCamera::LookAt(eye, target, o.up, intrinsics);
  canvas.image = cv::Mat(o.height_px, o.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  canvas.depth.assign(std::size_t(o.width_px) * o.height_px, std::numeric_limits<float>::infinity());

  if (in.fit) canvas.Mesh(MeshSuperquadric(*in.fit, 24), kModelColour);  // orange
  // Neighbouring parts alternate between orange and a darker brown so that their borders show.
  for (std::size_t i = 0; i < in.fit_parts.size(); ++i)
    canvas.Mesh(MeshSuperquadric(in.fit_parts[i], 24), i % 2 == 0 ? kModelColour : cv::Vec3b(40, 90, 170));
  std::vector<TriangleMesh> hands;
  for (std::size_t i = 0; i < in.hands.size(); ++i) {
    hands.push_back(MeshSuperquadric(in.hands[i].ellipsoid, 12));
    canvas.Mesh(hands.back(), i == 0 ? kHandColour : kOtherHandColour, 0.55);
  }
  // Points: depth-tested against the opaque surfaces with a small tolerance, so that points lying on
  // the fitted surface stay visible.
  for (std::size_t i = 0; i < in.cloud.points.size(); ++i) {
    cv::Point2d px;
    double z;
    if (!in.cloud.points[i].allFinite() || !canvas.ToPixel(in.cloud.points[i], &px, &z)) continue;
    const int x = static_cast<int>(px.x), y = static_cast<int>(px.y);
    if (x < 0 || y < 0 || x >= o.width_px || y >= o.height_px) continue;
    if (z > canvas.depth[std::size_t(y) * o.width_px + x] + 0.004) continue;
    cv::Scalar colour(120, 40, 20);
    if (in.cloud.has_rgb()) {
      const std::uint32_t c = in.cloud.rgb[i];
      colour = cv::Scalar(c & 0xFF, (c >> 8) & 0xFF, (c >> 16) & 0xFF);
    }
    cv::circle(canvas.image, {x, y}, o.point_radius_px, colour, cv::FILLED, cv::LINE_AA);
  }
  // The table after the opaque surfaces, translucent (no depth write): hidden where the model is in
  // front of it, the model seen through it where the table is in front.
  if (in.table && o.table_half_size_m > 0.0) {
    const Plane& t = *in.table;
    const Vector3d foot = target - t.SignedDistance(target) * t.normal;
    const Vector3d u = t.normal.unitOrthogonal() * o.table_half_size_m, v = t.normal.cross(u);
    const Vector3d c[4] = {foot - u - v, foot + u - v, foot + u + v, foot - u + v};
    canvas.Triangle(c[0], c[1], c[2], kTableColour, 0.45);
    canvas.Triangle(c[0], c[2], c[3], kTableColour, 0.45);
  }
  // The hands also as a veil over everything, where the model and the cloud hide them (half of the
  // hand ellipsoid lies inside the object by construction).
  for (std::size_t i = 0; i < hands.size(); ++i) canvas.Mesh(hands[i], i == 0 ? kHandColour : kOtherHandColour, 0.2, false);
  // The true shape as a faint veil over everything else (no depth write).
  if (in.truth) canvas.Mesh(*in.truth, cv::Vec3b(120, 120, 120), 0.25);
  for (const auto& h : in.hands) {
    const cv::Scalar axis_colour[3] = {{0, 0, 230}, {0, 170, 0}, {230, 0, 0}};
    for (int k = 0; k < 3; ++k) canvas.Line(h.position, h.position + o.axis_length_m * h.rotation.col(k), axis_colour[k], 3);
  }
  if (o.legend) DrawLegend(in, &canvas.image);
  return internal::EncodeMatPng(canvas.image);
}

}  // namespace sq
