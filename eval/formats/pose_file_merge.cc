#include "eval/formats/pose_file_merge.h"

#include <algorithm>
#include <unordered_map>

namespace rio10 {
namespace {

constexpr std::size_t kConflictsShown = 20;

struct Origin {
  const PoseRecord* record;
  const PoseFile* file;
};

bool SamePose(const PoseRecord& a, const PoseRecord& b) {
  return a.world_from_cam.rotation.coeffs() == b.world_from_cam.rotation.coeffs() &&
         a.world_from_cam.translation == b.world_from_cam.translation &&
         a.confidence == b.confidence;
}

std::string FileList(const std::vector<const PoseFile*>& files) {
  std::string out;
  for (std::size_t i = 0; i < files.size() && i < 3; ++i) out += (i ? ", " : "") + files[i]->name;
  if (files.size() > 3) out += " and " + std::to_string(files.size() - 3) + " more";
  return out;
}

Status CheckConfidenceColumns(const std::vector<PoseFile>& files,
                              const PoseFileMergeOptions& options) {
  std::vector<const PoseFile*> with, without;
  for (const PoseFile& f : files) (f.has_confidence ? with : without).push_back(&f);
  if (with.empty() || without.empty() || options.drop_confidence) return OkStatus();
  return Error{"the files mix poses with a confidence column (" + FileList(with) +
               ") and without (" + FileList(without) +
               "); give every file a 9th column, or pass --drop-confidence to merge without it"};
}

Status CheckUsable(const PoseFile& file) {
  if (file.usable()) return OkStatus();
  if (file.error_count() > 0) {
    return Error{file.name + " is unusable (" + std::to_string(file.error_count()) +
                 " errors); fix it before merging"};
  }
  return Error{file.name + " holds no finite pose"};
}

}  // namespace

std::string DescribeDuplicate(const PoseFileDuplicate& d) {
  return "frame " + d.frame.ToString() + ": " + d.first_file + " line " +
         std::to_string(d.first_line) + " and " + d.second_file + " line " +
         std::to_string(d.second_line);
}

Expected<PoseFileMerge> MergePoseFiles(const std::vector<PoseFile>& files,
                                       const PoseFileMergeOptions& options) {
  if (files.empty()) return Error{"no pose file to merge"};
  for (const PoseFile& f : files) {
    if (Status s = CheckUsable(f); !s) return s.error();
  }
  if (Status s = CheckConfidenceColumns(files, options); !s) return s.error();
  PoseFileMerge merge;
  merge.has_confidence = !options.drop_confidence && files.front().has_confidence;
  std::unordered_map<FrameId, Origin> first_of;
  std::vector<PoseFileDuplicate> conflicts;
  std::size_t conflict_count = 0;
  for (const PoseFile& file : files) {
    merge.non_finite_dropped += file.non_finite.size();
    for (const PoseRecord& r : file.records) {
      const auto [it, inserted] = first_of.try_emplace(r.frame, Origin{&r, &file});
      if (inserted) continue;
      const PoseFileDuplicate duplicate{r.frame, it->second.file->name, file.name,
                                        it->second.record->line, r.line};
      if (SamePose(*it->second.record, r)) {
        if (merge.exact_examples.size() < options.max_examples) {
          merge.exact_examples.push_back(duplicate);
        }
        ++merge.exact_duplicates;
      } else {
        if (conflicts.size() < kConflictsShown) conflicts.push_back(duplicate);
        ++conflict_count;
      }
    }
  }
  if (conflict_count > 0) {
    std::string message = std::to_string(conflict_count) +
                          " frame(s) have different poses in two files (nothing written):";
    for (const PoseFileDuplicate& c : conflicts) message += "\n  " + DescribeDuplicate(c);
    if (conflict_count > conflicts.size()) {
      message += "\n  ... and " + std::to_string(conflict_count - conflicts.size()) + " more";
    }
    return Error{message};
  }
  merge.records.reserve(first_of.size());
  for (const auto& [frame, origin] : first_of) {
    PoseRecord r = *origin.record;
    if (!merge.has_confidence) r.confidence.reset();
    merge.records.push_back(std::move(r));
  }
  std::sort(merge.records.begin(), merge.records.end(),
            [](const PoseRecord& a, const PoseRecord& b) { return a.frame < b.frame; });
  return merge;
}

}  // namespace rio10
