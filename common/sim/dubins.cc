#include "common/sim/dubins.h"

#include <algorithm>
#include <cmath>

#include "common/sim/geometry.h"

namespace airdrop {
namespace {

// Below this an arc is taken as no arc: the end of a turn computed as
// "almost a full turn" is rounding of "no turn at all" (straight ahead would
// otherwise become a 2 pi R loop).
constexpr double kFullTurnEps = 1e-9;  // rad
// Relative to the radius: circle centres closer than this coincide, and
// tangency conditions (centres 2R or 4R apart) hold within it.
constexpr double kRelativeEps = 1e-9;

struct Vec2 {
  double x = 0, z = 0;
};

Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.z + b.z}; }
Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.z - b.z}; }
Vec2 operator*(double k, Vec2 a) { return {k * a.x, k * a.z}; }
double Norm(Vec2 a) { return std::hypot(a.x, a.z); }
Vec2 Unit(double psi) { return {std::cos(psi), std::sin(psi)}; }

// +1 for a right (clockwise, psi increasing) turn, -1 for a left one.
int TurnSign(SegmentType type) {
  return type == SegmentType::kRight ? 1 : (type == SegmentType::kLeft ? -1 : 0);
}

// The centre of the turning circle of direction `sign` through `pose`: to
// the right of the nose for a right turn. The right normal of azimuth psi is
// the azimuth psi + pi/2, (-sin psi, cos psi).
Vec2 Centre(const Pose& pose, int sign, double radius) {
  return {pose.x - sign * radius * std::sin(pose.psi), pose.z + sign * radius * std::cos(pose.psi)};
}

// The heading of a vehicle on the circle of direction `sign` and centre
// `centre` when it is at `point`: the centre lies sign * R along its right
// normal, so that normal points along sign * (centre - point).
double HeadingOnCircle(Vec2 centre, Vec2 point, int sign) {
  const Vec2 normal = static_cast<double>(sign) * (centre - point);
  return WrapTwoPi(Azimuth(normal.x, normal.z) - 0.5 * kPi);
}

// The angle swept turning from heading `from` to heading `to` in direction
// `sign`, in [0, 2pi).
double TurnAngle(double from, double to, int sign) {
  const double angle = WrapTwoPi(sign * (to - from));
  return angle > kTwoPi - kFullTurnEps ? 0.0 : angle;
}

// The four turning circles of a start and a goal, computed once for all words.
struct Circles {
  const Pose& start;
  const Pose& goal;
  double radius;
  Vec2 start_left, start_right, goal_left, goal_right;

  Circles(const Pose& s, const Pose& g, double r)
      : start(s),
        goal(g),
        radius(r),
        start_left(Centre(s, -1, r)),
        start_right(Centre(s, 1, r)),
        goal_left(Centre(g, -1, r)),
        goal_right(Centre(g, 1, r)) {}
  Vec2 AtStart(int sign) const { return sign > 0 ? start_right : start_left; }
  Vec2 AtGoal(int sign) const { return sign > 0 ? goal_right : goal_left; }
};

DubinsPath MakePath(const Pose& start, double radius, DubinsWord word, double first, double middle,
                    double last) {
  DubinsPath path;
  path.start = start;
  path.radius = radius;
  path.word = word;
  path.lengths = {first, middle, last};
  return path;
}

// Arc, straight, arc with both arcs in direction `sign`: the outer common
// tangent, parallel to the line of centres, always exists.
DubinsPath SameSideTurns(const Circles& c, DubinsWord word, int sign) {
  const Pose& start = c.start;
  const Pose& goal = c.goal;
  const double radius = c.radius;
  const Vec2 centres = c.AtGoal(sign) - c.AtStart(sign);
  const double distance = Norm(centres);
  if (distance <= kRelativeEps * radius) {
    // One circle: a single arc (its tangent direction is undefined).
    return MakePath(start, radius, word, radius * TurnAngle(start.psi, goal.psi, sign), 0.0, 0.0);
  }
  const double straight_heading = Azimuth(centres.x, centres.z);
  return MakePath(start, radius, word, radius * TurnAngle(start.psi, straight_heading, sign),
                  distance, radius * TurnAngle(straight_heading, goal.psi, sign));
}

// Arc, straight, arc turning the other way: the inner (crossing) tangent,
// which needs the circles at least 2R apart. The straight segment of length
// p and heading phi joins points R off each centre on opposite sides, so the
// line of centres is (p, -2R sign) in the straight's (along, right) frame.
std::optional<DubinsPath> OppositeTurns(const Circles& c, DubinsWord word, int first_sign) {
  const Pose& start = c.start;
  const Pose& goal = c.goal;
  const double radius = c.radius;
  const Vec2 centres = c.AtGoal(-first_sign) - c.AtStart(first_sign);
  const double distance = Norm(centres);
  if (distance < 2.0 * radius * (1.0 - kRelativeEps)) return std::nullopt;
  const double straight = std::sqrt(std::max(0.0, distance * distance - 4.0 * radius * radius));
  const double straight_heading =
      Azimuth(centres.x, centres.z) + first_sign * std::atan2(2.0 * radius, straight);
  return MakePath(start, radius, word, radius * TurnAngle(start.psi, straight_heading, first_sign),
                  straight, radius * TurnAngle(straight_heading, goal.psi, -first_sign));
}

// Three arcs, the middle one the other way round: the middle circle touches
// both end circles, so its centre is 2R from each; it lies on either side of
// the line of centres, and the shorter of the two paths is kept.
std::optional<DubinsPath> ThreeTurns(const Circles& c, DubinsWord word, int outer_sign) {
  const Pose& start = c.start;
  const Pose& goal = c.goal;
  const double radius = c.radius;
  const Vec2 first_centre = c.AtStart(outer_sign);
  const Vec2 last_centre = c.AtGoal(outer_sign);
  // Beyond 4R no middle circle touches both (checked before any trig).
  const Vec2 centres = last_centre - first_centre;
  const double distance = Norm(centres);
  if (distance > 4.0 * radius * (1.0 + kRelativeEps)) return std::nullopt;
  const double half_angle = std::acos(std::clamp(distance / (4.0 * radius), -1.0, 1.0));
  // With coincident circles any direction works; the start heading is as good as any.
  const double base = distance > kRelativeEps * radius ? Azimuth(centres.x, centres.z) : start.psi;
  std::optional<DubinsPath> best;
  for (const double side : {1.0, -1.0}) {
    const Vec2 middle_centre = first_centre + (2.0 * radius) * Unit(base + side * half_angle);
    const Vec2 first_contact = 0.5 * (first_centre + middle_centre);
    const Vec2 second_contact = 0.5 * (middle_centre + last_centre);
    const double first_heading = HeadingOnCircle(first_centre, first_contact, outer_sign);
    const double second_heading = HeadingOnCircle(last_centre, second_contact, outer_sign);
    const DubinsPath path =
        MakePath(start, radius, word, radius * TurnAngle(start.psi, first_heading, outer_sign),
                 radius * TurnAngle(first_heading, second_heading, -outer_sign),
                 radius * TurnAngle(second_heading, goal.psi, outer_sign));
    if (!best || path.length() < best->length()) best = path;
  }
  return best;
}

}  // namespace

std::array<SegmentType, 3> SegmentsOf(DubinsWord word) {
  constexpr SegmentType kL = SegmentType::kLeft;
  constexpr SegmentType kS = SegmentType::kStraight;
  constexpr SegmentType kR = SegmentType::kRight;
  switch (word) {
    case DubinsWord::kLSL:
      return {kL, kS, kL};
    case DubinsWord::kRSR:
      return {kR, kS, kR};
    case DubinsWord::kLSR:
      return {kL, kS, kR};
    case DubinsWord::kRSL:
      return {kR, kS, kL};
    case DubinsWord::kRLR:
      return {kR, kL, kR};
    case DubinsWord::kLRL:
      return {kL, kR, kL};
  }
  return {kS, kS, kS};
}

const char* DubinsWordName(DubinsWord word) {
  switch (word) {
    case DubinsWord::kLSL:
      return "LSL";
    case DubinsWord::kRSR:
      return "RSR";
    case DubinsWord::kLSR:
      return "LSR";
    case DubinsWord::kRSL:
      return "RSL";
    case DubinsWord::kRLR:
      return "RLR";
    case DubinsWord::kLRL:
      return "LRL";
  }
  return "?";
}

namespace {

std::optional<DubinsPath> WordPath(const Circles& c, DubinsWord word) {
  switch (word) {
    case DubinsWord::kLSL:
      return SameSideTurns(c, word, -1);
    case DubinsWord::kRSR:
      return SameSideTurns(c, word, 1);
    case DubinsWord::kLSR:
      return OppositeTurns(c, word, -1);
    case DubinsWord::kRSL:
      return OppositeTurns(c, word, 1);
    case DubinsWord::kRLR:
      return ThreeTurns(c, word, 1);
    case DubinsWord::kLRL:
      return ThreeTurns(c, word, -1);
  }
  return std::nullopt;
}

}  // namespace

std::optional<DubinsPath> DubinsWordPath(const Pose& start, const Pose& goal, double radius,
                                         DubinsWord word) {
  if (!(radius > 0.0)) return std::nullopt;
  return WordPath(Circles(start, goal, radius), word);
}

DubinsPath ShortestDubinsPath(const Pose& start, const Pose& goal, double radius) {
  if (!(radius > 0.0)) return MakePath(start, radius, DubinsWord::kLSL, 0.0, 0.0, 0.0);
  const Circles circles(start, goal, radius);
  std::optional<DubinsPath> best;
  for (const DubinsWord word : kAllDubinsWords) {
    std::optional<DubinsPath> path = WordPath(circles, word);
    if (path && (!best || path->length() < best->length())) best = path;
  }
  // LSL and RSR always exist for a positive radius.
  return best ? *best : MakePath(start, radius, DubinsWord::kLSL, 0.0, 0.0, 0.0);
}

Pose AdvancePose(const Pose& pose, SegmentType type, double length, double radius) {
  const int sign = TurnSign(type);
  Pose next = pose;
  if (sign == 0) {
    next.x += length * std::cos(pose.psi);
    next.z += length * std::sin(pose.psi);
    next.psi = WrapTwoPi(pose.psi);
    return next;
  }
  // The chord of an arc of angle 2h has length 2 R sin h and points along the
  // mean heading (the same exact step as Propagate).
  const double half = 0.5 * length / radius;
  const double chord = 2.0 * radius * std::sin(half);
  const double mean_heading = pose.psi + sign * half;
  next.x += chord * std::cos(mean_heading);
  next.z += chord * std::sin(mean_heading);
  next.psi = WrapTwoPi(pose.psi + sign * 2.0 * half);
  return next;
}

Pose SamplePath(const DubinsPath& path, double s) {
  Pose pose = path.start;
  pose.psi = WrapTwoPi(pose.psi);
  double remaining = std::max(0.0, s);
  for (int i = 0; i < 3; ++i) {
    const double length = path.lengths[static_cast<size_t>(i)];
    if (remaining <= length) return AdvancePose(pose, path.segment(i), remaining, path.radius);
    pose = AdvancePose(pose, path.segment(i), length, path.radius);
    remaining -= length;
  }
  return AdvancePose(pose, SegmentType::kStraight, remaining, path.radius);
}

}  // namespace airdrop
