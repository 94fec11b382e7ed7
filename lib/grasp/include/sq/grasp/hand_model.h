// The simulated hand of the physics judge: a floating palm with digits, read from the
// `hand_model:` section of a hand in a robot file (docs/design.md, "A robot"; robot/icub.yaml).
//
// Palm frame: x towards the fingers (the hand frame's x), z the hand's palm normal, y = z x x; the
// origin is the hand frame's. A hand with palm normal -z (the iCub's left) is the same model turned
// half a turn about x, so one `hand_model` serves both hands (a YAML anchor in robot/icub.yaml).
#pragma once

#include <string>
#include <vector>

#include "sq/core/geometry.h"
#include "sq/core/status.h"

namespace YAML {
class Node;
}

namespace sq {

// One digit: a chain of capsule phalanges on hinges that curl it towards the palm normal (a finger
// or the thumb), or one box on a slide that moves it along `slide_axis` (a parallel-jaw finger).
struct DigitModel {
  std::string name;
  bool slide = false;
  Vector3d base = Vector3d::Zero();       // palm frame [m]: the first joint
  Vector3d direction = Vector3d::UnitX();  // palm frame, unit: the open digit (hinge) / the jaw's length (slide)
  std::vector<double> phalanges_m;        // hinge: one capsule and one joint per length [m]
  double radius_m = 0.007;                // hinge: capsule radius; slide: the jaw's half thickness [m]
  double half_width_m = 0.01;             // slide: the jaw's half width along the closing direction x y [m]
  Vector3d slide_axis = Vector3d::UnitX();  // slide: closing direction, palm frame, unit
  double open = 0.0, closed = 1.0;        // joint range: open and fully closed [rad | m]
  double effort = 0.1;                    // the closing effort's limit per joint [N m | N]
};

struct HandModel {
  std::string robot, hand;                // where it was read
  Vector3d palm_half_size_m{0.03, 0.025, 0.01};
  Vector3d palm_center_m{0.0, 0.0, -0.01};  // palm frame: the palm's surface at z = 0
  double mass_kg = 0.3;                   // the palm body's mass (digits: from their volume)
  double closing_time_s = 0.6;            // time from open to fully closed
  std::vector<DigitModel> digits;
  Matrix3d hand_from_palm = Matrix3d::Identity();  // columns: x, palm normal x x, palm normal
};

// Reads hands.<hand>.hand_model (and hands.<hand>.palm_normal) from a robot file. InvalidInput
// naming the file and the field when it is missing or malformed.
Expected<HandModel> ReadHandModel(const std::string& robot_path, const std::string& hand);
// The same from the hand's own node `h` (its palm_normal and hand_model), `path` naming it
// ("hands.right") in messages.
Status ParseHandModelNode(const YAML::Node& h, const std::string& path, HandModel* m);
Expected<HandModel> ParseHandModel(const std::string& yaml_text, const std::string& source, const std::string& hand);

}  // namespace sq
