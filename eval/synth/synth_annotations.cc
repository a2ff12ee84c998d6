#include "eval/synth/synth_annotations.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "metrics/object_symmetry.h"

namespace rio10 {
namespace {

constexpr double kMovedEpsilon = 1e-9;  // a transform closer to identity is "not moved"
constexpr double kNearGapM = 0.5;       // proximity predicates between objects this close
constexpr double kSizeRatio = 1.5;      // bigger/smaller when volumes differ by this factor

std::string SplitType(Split split) {
  switch (split) {
    case Split::kTrain:
      return "train";
    case Split::kVal:
      return "validation";
    case Split::kTest:
      return "test";
  }
  return "test";
}

bool IsIdentity(const Eigen::Isometry3d& t) {
  return (t.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() < kMovedEpsilon;
}

// World bounding box of an object in a scan.
Eigen::AlignedBox3d WorldBox(const SynthObject& o, const SynthObjectState& s) {
  Eigen::AlignedBox3d box;
  for (int c = 0; c < 8; ++c) {
    box.extend(s.world_from_object *
               o.local_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  }
  return box;
}

double Gap2d(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const double dx = std::max({0.0, a.min().x() - b.max().x(), b.min().x() - a.max().x()});
  const double dy = std::max({0.0, a.min().y() - b.max().y(), b.min().y() - a.max().y()});
  return std::hypot(dx, dy);
}

nlohmann::json Relation(int subject, int object, const SynthPredicate& p) {
  return nlohmann::json::array({subject, object, p.id, p.name});
}

}  // namespace

nlohmann::json ColumnMajor(const Eigen::Isometry3d& transform) {
  nlohmann::json out = nlohmann::json::array();
  const Eigen::Matrix4d& m = transform.matrix();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) out.push_back(m(r, c));
  }
  return out;
}

int Eigen13OfNyu40(int nyu40) {
  // NYU40 -> Eigen13 (1 bed, 2 books, 3 ceiling, 4 chair, 5 floor, 6 furniture, 7 objects,
  // 8 picture, 9 sofa, 10 table, 11 tv, 12 wall, 13 window).
  static constexpr std::array<int, 41> kMap = {0,  12, 5,  6, 1, 4, 9, 10, 12, 13, 6, 8,  6, 13,
                                               10, 6,  13, 6, 7, 7, 5, 7,  3,  2,  6, 11, 7, 7,
                                               7,  7,  7,  7, 7, 6, 7, 7,  7,  7,  7, 6,  7};
  return nyu40 >= 0 && nyu40 <= 40 ? kMap[static_cast<std::size_t>(nyu40)] : 0;
}

int Rio27OfLabel(const std::string& label) {
  static const std::map<std::string, int> kMap = {
      {"wall", 1},       {"floor", 2},    {"cabinet", 3}, {"bed", 4},    {"chair", 5},
      {"sofa", 6},       {"table", 7},    {"door", 8},    {"window", 9}, {"shelf", 11},
      {"pillow", 13},    {"ceiling", 15}, {"box", 20},    {"lamp", 24},  {"blanket", 26},
      {"trash can", 27}, {"rug", 2},      {"picture", 0}};
  const auto it = kMap.find(label);
  return it == kMap.end() ? 0 : it->second;
}

nlohmann::json Make3RScanJson(const std::vector<SynthSceneScans>& scenes) {
  nlohmann::json out = nlohmann::json::array();
  for (const SynthSceneScans& scene : scenes) {
    const SynthRoom& room = *scene.room;
    const SynthScan& reference = scene.scans.front();
    nlohmann::json entry;
    entry["reference"] = scene.sequences.front().ToString();
    entry["type"] = SplitType(scene.splits.front());
    // Look-alike groups: every ordered pair within a group, with the transform that maps the
    // source instance onto the target in the reference scan.
    std::map<int, std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < room.objects.size(); ++i) {
      if (room.objects[i].look_alike_group > 0 && reference.objects[i].present) {
        groups[room.objects[i].look_alike_group].push_back(i);
      }
    }
    nlohmann::json ambiguity = nlohmann::json::array();
    for (const auto& [group, members] : groups) {
      if (members.size() < 2) continue;
      nlohmann::json pairs = nlohmann::json::array();
      for (const std::size_t a : members) {
        for (const std::size_t b : members) {
          if (a == b) continue;
          pairs.push_back(
              {{"instance_source", room.objects[a].instance_id},
               {"instance_target", room.objects[b].instance_id},
               {"transform", ColumnMajor(reference.objects[b].world_from_object *
                                         reference.objects[a].world_from_object.inverse())}});
        }
      }
      ambiguity.push_back(std::move(pairs));
    }
    entry["ambiguity"] = std::move(ambiguity);
    nlohmann::json scans = nlohmann::json::array();
    for (std::size_t s = 1; s < scene.scans.size(); ++s) {
      const SynthScan& scan = scene.scans[s];
      nlohmann::json rigid = nlohmann::json::array(), removed = nlohmann::json::array(),
                     nonrigid = nlohmann::json::array(), added = nlohmann::json::array();
      for (std::size_t i = 0; i < room.objects.size(); ++i) {
        const SynthObject& o = room.objects[i];
        const bool in_ref = reference.objects[i].present, in_scan = scan.objects[i].present;
        if (in_ref && !in_scan) removed.push_back(o.instance_id);
        if (!in_ref && in_scan) added.push_back(o.instance_id);
        if (!in_ref || !in_scan) continue;
        if (o.deformable &&
            scan.objects[i].deformation_seed != reference.objects[i].deformation_seed) {
          nonrigid.push_back(o.instance_id);
          continue;
        }
        const Eigen::Isometry3d moved = RescanFromReference(reference, scan, i);
        if (IsIdentity(moved)) continue;
        rigid.push_back({{"instance_reference", o.instance_id},
                         {"instance_rescan", o.instance_id},
                         {"symmetry", ObjectSymmetryCode(o.symmetry)},
                         {"transform", ColumnMajor(moved)}});
      }
      scans.push_back({{"reference", scene.sequences[s].ToString()},
                       {"type", SplitType(scene.splits[s])},
                       {"transform", ColumnMajor(Eigen::Isometry3d::Identity())},
                       {"rigid", std::move(rigid)},
                       {"removed", std::move(removed)},
                       {"nonrigid", std::move(nonrigid)},
                       {"added", std::move(added)}});
    }
    entry["scans"] = std::move(scans);
    out.push_back(std::move(entry));
  }
  return out;
}

nlohmann::json MakeObjectsJson(const std::vector<SynthSceneScans>& scenes) {
  nlohmann::json scans = nlohmann::json::array();
  for (const SynthSceneScans& scene : scenes) {
    const SynthRoom& room = *scene.room;
    for (std::size_t s = 0; s < scene.scans.size(); ++s) {
      nlohmann::json objects = nlohmann::json::array();
      for (std::size_t i = 0; i < room.objects.size(); ++i) {
        const SynthObject& o = room.objects[i];
        if (!scene.scans[s].objects[i].present) continue;
        objects.push_back({{"id", std::to_string(o.instance_id)},
                           {"global_id", std::to_string(o.global_id)},
                           {"label", o.label},
                           {"nyu40", std::to_string(o.global_id)},
                           {"eigen13", std::to_string(Eigen13OfNyu40(o.global_id))},
                           {"rio27", std::to_string(Rio27OfLabel(o.label))},
                           {"symmetry", ObjectSymmetryCode(o.symmetry)}});
      }
      scans.push_back({{"scan", scene.sequences[s].ToString()}, {"objects", std::move(objects)}});
    }
  }
  return {{"scans", std::move(scans)}};
}

nlohmann::json MakeRelationshipsJson(const std::vector<SynthSceneScans>& scenes) {
  nlohmann::json scans = nlohmann::json::array();
  for (const SynthSceneScans& scene : scenes) {
    const SynthRoom& room = *scene.room;
    for (std::size_t s = 0; s < scene.scans.size(); ++s) {
      const SynthScan& scan = scene.scans[s];
      nlohmann::json relations = nlohmann::json::array();
      auto present = [&](int instance_id) {
        return instance_id > 0 && scan.objects[static_cast<std::size_t>(instance_id - 1)].present;
      };
      for (std::size_t i = 0; i < room.objects.size(); ++i) {
        const SynthObject& o = room.objects[i];
        if (!scan.objects[i].present || !present(o.support_id)) continue;
        switch (o.support) {
          case SynthSupport::kStandingOn:
            relations.push_back(Relation(o.instance_id, o.support_id, kPredicateStandingOn));
            break;
          case SynthSupport::kLyingOn:
            relations.push_back(Relation(o.instance_id, o.support_id, kPredicateLyingOn));
            break;
          case SynthSupport::kHangingOn:
            relations.push_back(Relation(o.instance_id, o.support_id, kPredicateHangingOn));
            break;
          case SynthSupport::kAttachedTo:
            relations.push_back(Relation(o.instance_id, o.support_id, kPredicateAttachedTo));
            break;
          case SynthSupport::kNone:
            break;
        }
      }
      for (std::size_t i = 0; i < room.objects.size(); ++i) {
        const SynthObject& a = room.objects[i];
        if (!scan.objects[i].present || a.structure) continue;
        const Eigen::AlignedBox3d box_a = WorldBox(a, scan.objects[i]);
        for (std::size_t j = 0; j < room.objects.size(); ++j) {
          const SynthObject& b = room.objects[j];
          if (i == j || !scan.objects[j].present || b.structure) continue;
          if (a.support_id == b.instance_id || b.support_id == a.instance_id) continue;
          const Eigen::AlignedBox3d box_b = WorldBox(b, scan.objects[j]);
          if (a.look_alike_group > 0 && a.look_alike_group == b.look_alike_group) {
            relations.push_back(Relation(a.instance_id, b.instance_id, kPredicateSameAs));
          }
          if (Gap2d(box_a, box_b) > kNearGapM) continue;
          // Canonical view: viewer at y = 0 looking along +Y, x to the right.
          const Eigen::Vector3d d = box_a.center() - box_b.center();
          if (std::abs(d.x()) >= std::abs(d.y())) {
            relations.push_back(Relation(a.instance_id, b.instance_id,
                                         d.x() < 0 ? kPredicateLeft : kPredicateRight));
          } else {
            relations.push_back(Relation(a.instance_id, b.instance_id,
                                         d.y() < 0 ? kPredicateFront : kPredicateBehind));
          }
          const double va = box_a.volume(), vb = box_b.volume();
          if (va > kSizeRatio * vb)
            relations.push_back(Relation(a.instance_id, b.instance_id, kPredicateBigger));
          if (vb > kSizeRatio * va)
            relations.push_back(Relation(a.instance_id, b.instance_id, kPredicateSmaller));
        }
      }
      scans.push_back(
          {{"scan", scene.sequences[s].ToString()}, {"relationships", std::move(relations)}});
    }
  }
  return {{"scans", std::move(scans)}};
}

}  // namespace rio10
