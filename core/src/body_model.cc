// Copyright poseinit authors.
#include "poseinit/core/body_model.h"

#include <cmath>
#include <stdexcept>

namespace poseinit {

const std::vector<std::string>& BodyLabels() {
  static const std::vector<std::string> labels = {
      "head",       "torso",     "crotch",    "left_hand",
      "right_hand", "left_foot", "right_foot"};
  return labels;
}

bool BodyProportions::Check(std::string* why) const {
  for (double value : {head, arm, trunk, leg}) {
    if (!std::isfinite(value) || value <= 0) {
      if (why != nullptr) *why = "body proportions must be positive and finite";
      return false;
    }
  }
  return true;
}

WeightedTree BodyModel(double height, const BodyProportions& proportions) {
  if (!std::isfinite(height) || height <= 0) {
    throw std::invalid_argument("body model: height must be positive, got " +
                                std::to_string(height));
  }
  std::string why;
  if (!proportions.Check(&why)) throw std::invalid_argument("body model: " + why);
  WeightedTree tree;
  for (int id = kHead; id <= kRightFoot; ++id) tree.AddVertex(id, BodyLabels()[id]);
  tree.AddEdge(kTorso, kHead, proportions.head * height);
  tree.AddEdge(kTorso, kCrotch, proportions.trunk * height);
  tree.AddEdge(kTorso, kLeftHand, proportions.arm * height);
  tree.AddEdge(kTorso, kRightHand, proportions.arm * height);
  tree.AddEdge(kCrotch, kLeftFoot, proportions.leg * height);
  tree.AddEdge(kCrotch, kRightFoot, proportions.leg * height);
  tree.SetRoot(kTorso);
  return tree;
}

}  // namespace poseinit
