// Shortest paths of bounded curvature between two poses (Dubins 1957): for a
// vehicle that flies forward at constant speed and turns no tighter than a
// radius R, the shortest path from one position and heading to another is
// one of six words of circular arcs (radius R) and a straight segment: LSL,
// RSR, LSR, RSL, RLR, LRL. This file computes each word's path, the shortest
// of them, and the pose at any arc length along a path.
//
// Conventions are the project's (spec §1): x North, z East, azimuth psi from
// North clockwise. R is a right turn: clockwise, psi increasing, a positive
// overload. L is a left turn. All lengths are in metres.
//
// Thread-safety: free functions of values; no state.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

namespace airdrop {

// A position and heading in the horizontal plane.
struct Pose {
  double x = 0, z = 0;  // m, x North, z East
  double psi = 0;       // azimuth, rad
};

enum class SegmentType : uint8_t { kLeft = 0, kStraight = 1, kRight = 2 };

// The six candidate words, named by their segments in flight order.
enum class DubinsWord : uint8_t { kLSL = 0, kRSR, kLSR, kRSL, kRLR, kLRL };
inline constexpr std::array<DubinsWord, 6> kAllDubinsWords = {DubinsWord::kLSL, DubinsWord::kRSR,
                                                              DubinsWord::kLSR, DubinsWord::kRSL,
                                                              DubinsWord::kRLR, DubinsWord::kLRL};

// The three segment types of a word, e.g. {kLeft, kStraight, kRight} for LSR.
std::array<SegmentType, 3> SegmentsOf(DubinsWord word);
const char* DubinsWordName(DubinsWord word);

// A path of three segments from `start`: segment i has type
// SegmentsOf(word)[i] and length lengths[i] >= 0 (an arc's angle is
// length / radius, below one full turn).
struct DubinsPath {
  Pose start;
  double radius = 0;
  DubinsWord word = DubinsWord::kLSL;
  std::array<double, 3> lengths{};

  double length() const { return lengths[0] + lengths[1] + lengths[2]; }
  SegmentType segment(int i) const { return SegmentsOf(word)[static_cast<size_t>(i)]; }
};

// The path of one word from start to goal with turn radius `radius` > 0, or
// nullopt when that word cannot join them (CSC words whose circles overlap
// the wrong way, CCC words whose circles are more than 4R apart).
// Near-degenerate geometry is resolved towards the shorter path: an arc that
// rounds to a full turn is taken as no arc, and coincident circles as a
// single arc.
std::optional<DubinsPath> DubinsWordPath(const Pose& start, const Pose& goal, double radius,
                                         DubinsWord word);

// The shortest of the six words (at least one always exists). Ties go to the
// word listed first in kAllDubinsWords.
DubinsPath ShortestDubinsPath(const Pose& start, const Pose& goal, double radius);

// The pose after flying arc length s along `path` (s <= 0 gives the start).
// Past the end the path continues straight on its final heading, so that a
// tracking controller can look ahead beyond the goal. psi is in [0, 2pi).
Pose SamplePath(const DubinsPath& path, double s);

// The pose after flying `length` metres of one segment type from `pose`, along
// an exact circular arc of `radius` for a turn.
Pose AdvancePose(const Pose& pose, SegmentType type, double length, double radius);

}  // namespace airdrop
