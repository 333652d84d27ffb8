// Is an accepted HumanSpheres message a plausible human body? The receiver checker has already
// bounded every value; this judges the message as a whole and against the data held before it.
// A person the host calls tracked or occluded must
//   - be carried by at least `min_spheres` spheres (a body is never one point);
//   - fit a body: every sphere centre within `max_body_radius_m` of the centres' mean;
//   - not move faster than a human can: a sphere present in the previous message of the same
//     tracker id moved at most max_speed_m_s x interval + noise_m since then, the interval being
//     the larger of the two capture times' difference and the caller's receive interval (a
//     tracker's capture time is that of its oldest measurement, which may stay put while newer
//     sensors move the body).
// Lost and implausible people are not judged here: the safety loop stops for them anyway.
//
// Pure, allocation-free, no exceptions; cost O(humans x spheres) (about 0.3 µs at capacity).
#pragma once

#include <cstdint>

#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/safety/separation.hpp"

namespace hybridcell::safety {

struct BodyPlausibilityConfig {
  std::uint8_t min_spheres = 8;  // the host's body model sends 22 (19 bones, head, hands)
  // Half of a 2.5 m reach (hand over head to foot) plus slack for the sphere padding.
  double max_body_radius_m = 1.5;
  // ISO 13855 takes 2.0 m/s for walking; a hand swing reaches about 4 m/s. Above this a
  // sphere "teleports": a tracker swap or a corrupted estimate, never a real person.
  double max_speed_m_s = 5.0;
  double noise_m = 0.15;  // per-frame jitter of one sphere centre the speed bound tolerates
};

enum class BodyVerdict : std::uint8_t {
  kPlausible = 0,
  kTooFewSpheres,
  kTooLarge,
  kTooFast,
};
const char* to_string(BodyVerdict v);

// `previous`: the snapshot held before `msg` (nullptr: none, so no speed check);
// `received_interval_s`: time between the two messages' arrival. The first implausible person
// decides the verdict.
[[nodiscard]] BodyVerdict judge_bodies(const protocol::HumanSpheres& msg,
                                       const HumanSnapshot* previous, double received_interval_s,
                                       const BodyPlausibilityConfig& config);

}  // namespace hybridcell::safety
