// Tests only (header-only): the reconstruction attack on the per-frame truth of a published
// summary.json (schemas/summary.schema.json), as the trial ran it. The attacker gave its frames
// distinct confidences (so it knows each frame's rank) and knows which frames are in which
// scene and sequence (the frame list is public). From the summary it takes every group of
// frames whose number of correct frames (dt < 0.05 m and dr < 5 deg, the e_a criterion) it can
// compute: the split, each published scene and sequence row, the rest of a parent outside its
// published rows, each step of the precision/recall curve. Each frame is then guessed as the
// majority of the smallest such group holding it (the best guess from counts alone).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

namespace rio10::testing {

struct AttackedFrame {
  std::string scene;     // "seq01"
  std::string sequence;  // "seq01_03"
  double confidence = 0;
};

struct AttackOutcome {
  double accuracy = 0;             // guessed outcomes that are right
  double baseline = 0;             // guessing the overall majority for every frame
  std::size_t smallest_group = 0;  // the smallest group with a known count
};

namespace attack_detail {

struct Group {
  std::vector<std::size_t> frames;
  long correct = 0;
};

inline long CountOf(const nlohmann::json& metrics, std::size_t frames) {
  return std::lround(metrics.at("e_a_0.05m_5deg").get<double>() * static_cast<double>(frames));
}

// Rows of `rows` (per_scene or per_sequence) keyed by `key`, inside `parent`: their groups and
// the group of the parent's frames outside the published rows.
inline void AddRows(const nlohmann::json& rows, const char* key, const Group& parent,
                    const std::vector<AttackedFrame>& frames, bool by_scene,
                    std::vector<Group>& groups) {
  Group rest = parent;
  for (const nlohmann::json& row : rows) {
    if (!row.at("metrics").is_object()) continue;
    const std::string name = row.at(key).get<std::string>();
    Group group;
    for (const std::size_t i : parent.frames) {
      if ((by_scene ? frames[i].scene : frames[i].sequence) == name) group.frames.push_back(i);
    }
    if (group.frames.empty()) continue;
    group.correct = CountOf(row.at("metrics"), group.frames.size());
    std::erase_if(rest.frames, [&](std::size_t i) {
      return std::find(group.frames.begin(), group.frames.end(), i) != group.frames.end();
    });
    rest.correct -= group.correct;
    groups.push_back(group);
  }
  if (!rest.frames.empty()) groups.push_back(rest);
}

}  // namespace attack_detail

// `truth[i]`: frame i was correct. The summary covers exactly `frames`, all predicted.
inline AttackOutcome ReconstructOutcomes(const nlohmann::json& summary,
                                         const std::vector<AttackedFrame>& frames,
                                         const std::vector<bool>& truth) {
  using attack_detail::Group;
  const std::size_t n = frames.size();
  std::vector<Group> groups;
  Group all;
  all.frames.resize(n);
  std::iota(all.frames.begin(), all.frames.end(), std::size_t{0});
  all.correct = attack_detail::CountOf(summary.at("metrics"), n);
  groups.push_back(all);
  attack_detail::AddRows(summary.at("per_scene"), "scene", all, frames, true, groups);
  for (const nlohmann::json& scene : summary.at("per_scene")) {
    if (!scene.at("metrics").is_object()) continue;
    Group parent;
    for (std::size_t i = 0; i < n; ++i) {
      if (frames[i].scene == scene.at("scene").get<std::string>()) parent.frames.push_back(i);
    }
    parent.correct = attack_detail::CountOf(scene.at("metrics"), parent.frames.size());
    attack_detail::AddRows(summary.at("per_sequence"), "sequence", parent, frames, false, groups);
  }
  const nlohmann::json& confidence = summary.at("confidence");
  if (confidence.is_object() && confidence.at("recall").is_array()) {
    std::vector<std::size_t> by_rank(n);
    std::iota(by_rank.begin(), by_rank.end(), std::size_t{0});
    std::stable_sort(by_rank.begin(), by_rank.end(), [&](std::size_t a, std::size_t b) {
      return frames[a].confidence > frames[b].confidence;
    });
    long accepted_before = 0, correct_before = 0;
    for (std::size_t k = 1; k < confidence.at("recall").size(); ++k) {
      const long accepted =
          std::lround(confidence.at("recall")[k].get<double>() * static_cast<double>(n));
      const long correct =
          std::lround(confidence.at("precision")[k].get<double>() * static_cast<double>(accepted));
      Group step;
      for (long r = accepted_before; r < accepted; ++r) step.frames.push_back(by_rank[r]);
      step.correct = correct - correct_before;
      if (!step.frames.empty()) groups.push_back(step);
      accepted_before = accepted;
      correct_before = correct;
    }
  }
  AttackOutcome outcome;
  outcome.smallest_group = n;
  std::vector<const Group*> smallest(n, &groups.front());
  for (const Group& g : groups) {
    outcome.smallest_group = std::min(outcome.smallest_group, g.frames.size());
    for (const std::size_t i : g.frames) {
      if (g.frames.size() < smallest[i]->frames.size()) smallest[i] = &g;
    }
  }
  std::size_t right = 0, correct_frames = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool guess = 2 * smallest[i]->correct > static_cast<long>(smallest[i]->frames.size());
    right += guess == truth[i];
    correct_frames += truth[i];
  }
  outcome.accuracy = static_cast<double>(right) / static_cast<double>(n);
  outcome.baseline =
      static_cast<double>(std::max(correct_frames, n - correct_frames)) / static_cast<double>(n);
  return outcome;
}

}  // namespace rio10::testing
