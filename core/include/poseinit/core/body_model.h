// Copyright poseinit authors. The 7-vertex body model (the pattern tree).
#pragma once

#include <string>
#include <vector>

#include "poseinit/core/weighted_tree.h"

namespace poseinit {

/// Vertex ids of the body model, also its labels' order.
enum BodyVertex {
  kHead = 0,
  kTorso = 1,
  kCrotch = 2,
  kLeftHand = 3,
  kRightHand = 4,
  kLeftFoot = 5,
  kRightFoot = 6,
};

/// "head", "torso", "crotch", "left_hand", "right_hand", "left_foot",
/// "right_foot", indexed by BodyVertex.
const std::vector<std::string>& BodyLabels();

/// Skeleton lengths of the body model as fractions of body height, from the
/// segment proportions of Drillis, Contini and Bluestein (1964):
struct BodyProportions {
  /// Torso (shoulder-level junction) to head: 1.000 - 0.818 (shoulder
  /// height), the neck and head above the shoulders.
  double head = 0.182;
  /// Torso to hand: half the shoulder width (0.259 / 2) + upper arm 0.186 +
  /// forearm 0.146, to the wrist, where a curve skeleton of a closed hand
  /// ends.
  double arm = 0.4615;
  /// Torso to crotch: shoulder height 0.818 - hip (trochanter) height 0.530.
  double trunk = 0.288;
  /// Crotch to foot: hip height 0.530 to the floor.
  double leg = 0.530;

  bool Check(std::string* why = nullptr) const;
};

/// The body model for a subject `height` tall (metres, or any unit: weights
/// come out in the same unit): head, torso (degree 4: head, crotch, both
/// hands), crotch (degree 3: torso, both feet), hands and feet; ids as
/// BodyVertex, labels as BodyLabels(), rooted at the torso. Throws
/// std::invalid_argument for a height that is not positive and finite.
WeightedTree BodyModel(double height = 1.75,
                       const BodyProportions& proportions = BodyProportions());

}  // namespace poseinit
