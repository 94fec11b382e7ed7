#include "sq/grasp/hand_model.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "sq/grasp/yaml_fields.h"
#include "sq/io/file_io.h"

namespace sq {
namespace {


using yaml::kDeg;
using yaml::Numbers;
using yaml::Positive;

// A vector of 3 numbers; unit: a non-zero direction, normalised.
Expected<Vector3d> Vec3(const YAML::Node& n, const std::string& path, bool unit) {
  return unit ? yaml::UnitVector(n, path) : yaml::Vector(n, path);
}

// n[key], when present, into *out: a number > 0 (an error naming p.key otherwise).
Status OptionalPositive(const YAML::Node& n, const char* key, const std::string& p, double* out) {
  if (!n[key]) return Status::Ok();
  auto v = Positive(n[key], p + "." + key);
  if (!v.ok()) return v.status();
  *out = *v;
  return Status::Ok();
}

Status ParseDigit(const YAML::Node& n, const std::string& p, DigitModel* d) {
  if (!n.IsMap()) return InvalidInput(p + ": expected a map {name, joint, base, direction, ...}");
  d->name = n["name"] && n["name"].IsScalar() ? n["name"].Scalar() : p;
  const std::string joint = n["joint"] && n["joint"].IsScalar() ? n["joint"].Scalar() : "hinge";
  if (joint != "hinge" && joint != "slide") return InvalidInput(p + ".joint: expected hinge or slide");
  d->slide = joint == "slide";
  for (const char* key : {"base", "direction", "range", "effort"})
    if (!n[key]) return InvalidInput(p + "." + key + ": missing");
  auto base = Vec3(n["base"], p + ".base", false);
  if (!base.ok()) return base.status();
  d->base = *base;
  auto dir = Vec3(n["direction"], p + ".direction", true);
  if (!dir.ok()) return dir.status();
  d->direction = *dir;
  auto range = Numbers(n["range"], 2, p + ".range");
  if (!range.ok()) return range.status();
  const double scale = d->slide ? 1.0 : kDeg;  // slide ranges in metres, hinge ranges in degrees
  d->open = (*range)[0] * scale;
  d->closed = (*range)[1] * scale;
  if (d->open == d->closed) return InvalidInput(p + ".range: open and closed must differ");
  auto effort = Positive(n["effort"], p + ".effort");
  if (!effort.ok()) return effort.status();
  d->effort = *effort;
  SQ_RETURN_IF_ERROR(OptionalPositive(n, "radius", p, &d->radius_m));
  if (d->slide) {
    for (const char* key : {"length", "slide_axis"})
      if (!n[key]) return InvalidInput(p + "." + key + ": missing");
    auto length = Positive(n["length"], p + ".length");
    if (!length.ok()) return length.status();
    d->phalanges_m = {*length};
    auto axis = Vec3(n["slide_axis"], p + ".slide_axis", true);
    if (!axis.ok()) return axis.status();
    d->slide_axis = *axis;
    SQ_RETURN_IF_ERROR(OptionalPositive(n, "half_width", p, &d->half_width_m));
    return Status::Ok();
  }
  if (!n["phalanges"]) return InvalidInput(p + ".phalanges: missing");
  auto ph = Numbers(n["phalanges"], 0, p + ".phalanges");
  if (!ph.ok()) return ph.status();
  if ((ph->array() <= 0.0).any()) return InvalidInput(p + ".phalanges: lengths must be > 0");
  if (ph->size() > 4) return InvalidInput(p + ".phalanges: at most 4");
  d->phalanges_m.assign(ph->data(), ph->data() + ph->size());
  if (std::abs(d->direction.z()) > 0.99) return InvalidInput(p + ".direction: must not be along the palm normal");
  return Status::Ok();
}

}  // namespace

Status ParseHandModelNode(const YAML::Node& h, const std::string& hp, HandModel* m) {
  auto normal = Vec3(h["palm_normal"], hp + ".palm_normal", true);
  if (!normal.ok()) return normal.status();
  const YAML::Node n = h["hand_model"];
  const std::string p = hp + ".hand_model";
  if (!n || !n.IsMap()) return InvalidInput(p + ": missing (the simulated hand; see robot/icub.yaml)");
  // Palm frame x is the hand's x; the palm normal must be across it.
  const Vector3d x = Vector3d::UnitX();
  if (std::abs(normal->dot(x)) > 1e-6) return InvalidInput(hp + ".palm_normal: must be perpendicular to the hand's x");
  m->hand_from_palm.col(0) = x;
  m->hand_from_palm.col(1) = normal->cross(x);
  m->hand_from_palm.col(2) = *normal;
  if (n["palm"]) {
    const YAML::Node palm = n["palm"];
    if (!palm.IsMap() || !palm["size"]) return InvalidInput(p + ".palm: expected {size, center}");
    auto size = Vec3(palm["size"], p + ".palm.size", false);
    if (!size.ok()) return size.status();
    if (size->minCoeff() <= 0.0) return InvalidInput(p + ".palm.size: half extents must be > 0");
    m->palm_half_size_m = *size;
    m->palm_center_m = Vector3d(0, 0, -size->z());
    if (palm["center"]) {
      auto c = Vec3(palm["center"], p + ".palm.center", false);
      if (!c.ok()) return c.status();
      m->palm_center_m = *c;
    }
  }
  SQ_RETURN_IF_ERROR(OptionalPositive(n, "mass_kg", p, &m->mass_kg));
  SQ_RETURN_IF_ERROR(OptionalPositive(n, "closing_time_s", p, &m->closing_time_s));
  const YAML::Node ds = n["digits"];
  if (!ds || !ds.IsSequence() || ds.size() == 0) return InvalidInput(p + ".digits: expected a list of digits");
  for (std::size_t i = 0; i < ds.size(); ++i) {
    DigitModel d;
    SQ_RETURN_IF_ERROR(ParseDigit(ds[i], p + ".digits[" + std::to_string(i) + "]", &d));
    m->digits.push_back(d);
  }
  return Status::Ok();
}

namespace {

Status ParseModel(const YAML::Node& root, const std::string& hand, HandModel* m) {
  if (!root.IsMap() || !root["hands"] || !root["hands"].IsMap()) return InvalidInput("hands: missing");
  const YAML::Node h = root["hands"][hand];
  const std::string hp = "hands." + hand;
  if (!h || !h.IsMap()) return InvalidInput(hp + ": no such hand");
  return ParseHandModelNode(h, hp, m);
}

}  // namespace

Expected<HandModel> ParseHandModel(const std::string& yaml_text, const std::string& source, const std::string& hand) {
  HandModel m;
  m.robot = source;
  m.hand = hand;
  SQ_RETURN_IF_ERROR(yaml::ParseYaml(yaml_text, source, [&](const YAML::Node& root) { return ParseModel(root, hand, &m); }));
  return m;
}

Expected<HandModel> ReadHandModel(const std::string& robot_path, const std::string& hand) {
  HandModel m;
  m.robot = DisplayName(robot_path);
  m.hand = hand;
  SQ_RETURN_IF_ERROR(yaml::ParseYamlFile(robot_path, [&](const YAML::Node& root) { return ParseModel(root, hand, &m); }));
  return m;
}

}  // namespace sq
