// Annotation files of the synthetic world, derived from its geometry (docs/SYNTHETIC.md):
//   3RScan.json (docs/METRICS.md#object-re-localization): per scene the reference scan (the
//   training sequence) and its
//     re-scans with the rigid changes (instance ids, symmetry code of metrics/object_symmetry.h,
//     16-number COLUMN-MAJOR transform moving the instance from the reference into the re-scan),
//     removed and nonrigid instance ids, and the look-alike ambiguity groups; extra per-scan
//     fields "type" (split) and "added" (instances absent from the reference).
//   objects.json / relationships.json (3DSSG, docs/METRICS.md#scene-retrieval), one entry per scan.
//   Predicates:
//     support (standing on, lying on, hanging on, attached to) from how objects rest;
//     proximity (left, right, front, behind) between nearby objects in the canonical view of a
//     viewer standing at the room's y = 0 wall looking along +Y (x to the right);
//     comparative (bigger than, smaller than by bounding-box volume, same as for look-alikes).
//     Predicate ids are 3DSSG's relationships.txt indices.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/formats/frame_id.h"
#include "eval/synth/synth_rescan.h"
#include "eval/synth/synth_room.h"

namespace rio10 {

struct SynthSceneScans {
  const SynthRoom* room = nullptr;
  std::vector<SynthScan> scans;       // scans[0] is the reference
  std::vector<SequenceId> sequences;  // parallel to scans
  std::vector<Split> splits;          // parallel to scans
};

// The 3DSSG predicate ids used (index in 3DSSG's relationships.txt).
struct SynthPredicate {
  int id;
  const char* name;
};
inline constexpr SynthPredicate kPredicateLeft{2, "left"};
inline constexpr SynthPredicate kPredicateRight{3, "right"};
inline constexpr SynthPredicate kPredicateFront{4, "front"};
inline constexpr SynthPredicate kPredicateBehind{5, "behind"};
inline constexpr SynthPredicate kPredicateBigger{8, "bigger than"};
inline constexpr SynthPredicate kPredicateSmaller{9, "smaller than"};
inline constexpr SynthPredicate kPredicateSameAs{13, "same as"};
inline constexpr SynthPredicate kPredicateAttachedTo{14, "attached to"};
inline constexpr SynthPredicate kPredicateStandingOn{15, "standing on"};
inline constexpr SynthPredicate kPredicateLyingOn{16, "lying on"};
inline constexpr SynthPredicate kPredicateHangingOn{17, "hanging on"};

// 16 numbers, column-major (translation at 12..14).
nlohmann::json ColumnMajor(const Eigen::Isometry3d& transform);

nlohmann::json Make3RScanJson(const std::vector<SynthSceneScans>& scenes);
nlohmann::json MakeObjectsJson(const std::vector<SynthSceneScans>& scenes);
nlohmann::json MakeRelationshipsJson(const std::vector<SynthSceneScans>& scenes);

// Eigen13 id of an NYU40 id and RIO27 id of a label, for labels.ply and objects.json (this
// project's mapping, documented in docs/SYNTHETIC.md; 0 = unmapped).
int Eigen13OfNyu40(int nyu40);
int Rio27OfLabel(const std::string& label);

}  // namespace rio10
