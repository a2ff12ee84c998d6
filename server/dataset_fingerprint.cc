#include "server/dataset_fingerprint.h"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <vector>

#include "eval/dataset/depth_png.h"
#include "eval/dataset/depth_store.h"
#include "eval/dataset/depth_store_codec.h"
#include "metrics/base/file_io.h"
#include "metrics/base/progress.h"
#include "submissions/crypto.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kHeader = "rio10.dataset-fingerprint/2";
constexpr std::string_view kCacheHeader = "rio10.depth-checksums/1";
// A cached checksum counts only for a file modified this long before it was computed: a
// rewrite within one timestamp tick keeps size and mtime (git's "racily clean" problem).
constexpr std::int64_t kRacyWindowNs = 2'000'000'000;

struct FileStamp {
  bool exists = false;
  std::uint64_t size_bytes = 0;
  std::int64_t mtime_ns = 0;
};

FileStamp StampOf(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return {};
  return {true, static_cast<std::uint64_t>(st.st_size),
          static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The depth map of one frame and where its checksum comes from.
struct FrameDepth {
  FrameId frame;
  fs::path file;
  FileStamp stamp;
  std::optional<std::uint64_t> checksum;  // nullopt: missing or unreadable
};

// One sequence of a split with its cache file: "name size mtime_ns checksum" per depth map.
struct SequenceDepths {
  Split split = Split::kVal;
  SequenceId sequence;
  fs::path dir;
  fs::path cache_file;  // empty: no cache
  std::vector<FrameDepth> frames;
  bool cache_changed = false;
  std::string poses_digest;  // val without val_gt.txt: the pose.txt files are its ground truth
};

struct CachedChecksum {
  std::uint64_t size_bytes = 0;
  std::int64_t mtime_ns = 0;
  std::uint64_t checksum = 0;
};

fs::path CacheFileOf(const fs::path& cache_dir, const fs::path& sequence_dir) {
  if (cache_dir.empty()) return {};
  return cache_dir / "depth-checksums" / (Sha256Hex(sequence_dir.string()).substr(0, 32) + ".txt");
}

// The cache of `dir`, empty when absent, of another folder or unreadable (all recomputed).
std::unordered_map<std::string, CachedChecksum> LoadCache(const fs::path& cache_file,
                                                          const fs::path& dir) {
  std::unordered_map<std::string, CachedChecksum> cache;
  if (cache_file.empty()) return cache;
  Expected<std::string> text = ReadFile(cache_file);
  if (!text.ok()) return cache;
  std::istringstream in(*text);
  std::string line;
  std::int64_t computed_ns = 0;
  if (!std::getline(in, line) || line != std::string(kCacheHeader) + " " + dir.string()) {
    return cache;
  }
  if (!std::getline(in, line) ||
      std::sscanf(line.c_str(), "computed_ns %" SCNd64, &computed_ns) != 1) {
    return cache;
  }
  while (std::getline(in, line)) {
    char name[256];
    CachedChecksum entry;
    if (std::sscanf(line.c_str(), "%255s %" SCNu64 " %" SCNd64 " %" SCNx64, name, &entry.size_bytes,
                    &entry.mtime_ns, &entry.checksum) != 4) {
      return {};
    }
    if (entry.mtime_ns + kRacyWindowNs < computed_ns) cache.emplace(name, entry);
  }
  return cache;
}

// Best effort: a cache that cannot be written (a read-only home) only costs time next start.
void SaveCache(const SequenceDepths& sequence, std::int64_t computed_ns) {
  if (sequence.cache_file.empty() || !sequence.cache_changed) return;
  std::string text = std::string(kCacheHeader) + " " + sequence.dir.string() + "\n";
  text += "computed_ns " + std::to_string(computed_ns) + "\n";
  char line[400];
  for (const FrameDepth& f : sequence.frames) {
    if (!f.checksum) continue;
    std::snprintf(line, sizeof(line), "%s %" PRIu64 " %" PRId64 " %016" PRIx64 "\n",
                  f.file.filename().c_str(), f.stamp.size_bytes, f.stamp.mtime_ns, *f.checksum);
    text += line;
  }
  (void)WriteFileAtomically(sequence.cache_file, text);
}

// The split's frames grouped by sequence, checksums taken from the cache where it is valid.
Expected<std::vector<SequenceDepths>> ListDepths(const Dataset& dataset, Split split,
                                                 const fs::path& cache_dir) {
  Expected<std::vector<FrameId>> frames = dataset.ListFrames(split);
  if (!frames.ok()) return frames.error();
  std::vector<SequenceDepths> sequences;
  std::unordered_map<std::string, CachedChecksum> cache;
  for (const FrameId& frame : *frames) {
    if (sequences.empty() || !(sequences.back().sequence == frame.sequence)) {
      SequenceDepths next;
      next.split = split;
      next.sequence = frame.sequence;
      std::error_code ec;
      next.dir = fs::weakly_canonical(fs::absolute(dataset.SequenceDir(frame.sequence)), ec);
      if (ec) next.dir = fs::absolute(dataset.SequenceDir(frame.sequence));
      next.cache_file = CacheFileOf(cache_dir, next.dir);
      cache = LoadCache(next.cache_file, next.dir);
      sequences.push_back(std::move(next));
    }
    FrameDepth depth;
    depth.frame = frame;
    depth.file = dataset.DepthPath(frame);
    depth.stamp = StampOf(depth.file);
    const auto cached = cache.find(depth.file.filename().string());
    if (depth.stamp.exists && cached != cache.end() &&
        cached->second.size_bytes == depth.stamp.size_bytes &&
        cached->second.mtime_ns == depth.stamp.mtime_ns) {
      depth.checksum = cached->second.checksum;
    } else {
      sequences.back().cache_changed = true;  // new, changed or gone: rewrite the cache
    }
    sequences.back().frames.push_back(std::move(depth));
  }
  return sequences;
}

// Decodes every depth map without a checksum yet, on `threads` threads, with progress.
void ComputeChecksums(std::vector<SequenceDepths>& sequences, const FingerprintOptions& options) {
  std::vector<FrameDepth*> unread;
  for (SequenceDepths& s : sequences) {
    for (FrameDepth& f : s.frames) {
      if (!f.checksum && f.stamp.exists) unread.push_back(&f);
    }
  }
  if (unread.empty()) return;
  Progress progress("dataset fingerprint: depth maps read", unread.size(), options.quiet);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    DepthImage depth_mm;
    for (std::size_t i = next.fetch_add(1); i < unread.size(); i = next.fetch_add(1)) {
      FrameDepth& f = *unread[i];
      if (ReadDepthPngFast(f.file, &depth_mm).ok()) {
        f.checksum = DepthPixelChecksum(depth_mm.pixels.data(), depth_mm.pixels.size());
      }
      progress.Advance();
    }
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min<std::size_t>(
      unread.size(), options.threads > 0 ? static_cast<std::size_t>(options.threads) : cores);
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  progress.Finish();
}

// The split's checksums from its depth store's index instead of the PNGs.
Status TakeChecksumsFromStore(std::vector<SequenceDepths>& sequences, Split split,
                              const fs::path& store_path) {
  Expected<DepthStore> store = DepthStore::Open(store_path);
  if (!store.ok()) return store.error();
  if (store->split() != split) {
    return Error{store_path.string() + ": the depth store holds the " +
                 std::string(SplitName(store->split())) + " split, not " +
                 std::string(SplitName(split))};
  }
  for (SequenceDepths& s : sequences) {
    s.cache_changed = false;  // the PNGs' cache is neither read nor written
    for (FrameDepth& f : s.frames) {
      f.checksum = store->PixelChecksum(f.frame);
      if (!f.checksum) {
        return Error{store_path.string() + ": frame " + f.frame.ToString() + " of the " +
                     std::string(SplitName(split)) +
                     " split is not in the depth store (re-pack it with `rio10 pack-depth`)"};
      }
    }
  }
  return OkStatus();
}

std::string SequenceLine(const SequenceDepths& s) {
  std::string keys, depths;
  int missing = 0;
  char entry[64];
  for (const FrameDepth& f : s.frames) {
    keys.append(std::to_string(f.frame.Key())).append("\n");
    if (f.checksum) {
      std::snprintf(entry, sizeof(entry), "%016" PRIx64 "\n", *f.checksum);
      depths.append(entry);
    } else {
      ++missing;
      depths.append("-\n");
    }
  }
  return std::string(SplitName(s.split)) + " " + s.sequence.ToString() +
         " frames=" + std::to_string(s.frames.size()) + " list=" + Sha256Hex(keys).substr(0, 32) +
         " depth=" + Sha256Hex(depths).substr(0, 32) + " missing=" + std::to_string(missing) +
         (s.poses_digest.empty() ? "" : " poses=" + s.poses_digest) + "\n";
}

// The pose.txt files of a sequence, in frame order ("-" for a missing one).
std::string PosesDigest(const Dataset& dataset, const SequenceDepths& s) {
  std::string digests;
  for (const FrameDepth& f : s.frames) {
    Expected<std::string> text = ReadFile(dataset.PosePath(f.frame));
    digests.append(text.ok() ? Sha256Hex(*text) : "-").append("\n");
  }
  return Sha256Hex(digests).substr(0, 32);
}

// "KEY1 KEY2" -> "field=value ..." of a fingerprint's lines after the header.
std::map<std::string, std::string> PartsOf(std::string_view fingerprint) {
  std::map<std::string, std::string> parts;
  std::istringstream in{std::string(fingerprint)};
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    const std::size_t first = line.find(' ');
    const std::size_t second = first == std::string::npos ? first : line.find(' ', first + 1);
    if (second == std::string::npos) continue;
    parts[line.substr(0, second)] = line.substr(second + 1);
  }
  return parts;
}

std::string FieldOf(const std::string& fields, const std::string& name) {
  const std::size_t at = (" " + fields).find(" " + name + "=");
  if (at == std::string::npos) return "";
  const std::size_t start = at + name.size() + 1;
  return fields.substr(start, fields.find(' ', start) - start);
}

}  // namespace

fs::path DefaultFingerprintCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return fs::path(xdg) / "rio10";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return fs::path(home) / ".cache" / "rio10";
  }
  return {};
}

Expected<std::string> DatasetFingerprint(const Dataset& dataset, const fs::path& hidden_gt_dir,
                                         const FingerprintOptions& options) {
  const fs::path cache_dir =
      options.cache_dir.empty() ? DefaultFingerprintCacheDir() : options.cache_dir;
  std::vector<SequenceDepths> sequences;
  for (const Split split : {Split::kVal, Split::kTest}) {
    Expected<std::vector<SequenceDepths>> listed = ListDepths(dataset, split, cache_dir);
    if (!listed.ok()) return listed.error();
    const std::optional<fs::path>& store =
        split == Split::kVal ? options.val_depth_store : options.test_depth_store;
    if (store) {
      if (Status taken = TakeChecksumsFromStore(*listed, split, *store); !taken.ok()) {
        return taken.error();
      }
    }
    const bool poses_are_truth =
        split == Split::kVal && !fs::is_regular_file(hidden_gt_dir / "val_gt.txt");
    for (SequenceDepths& s : *listed) {
      if (poses_are_truth) s.poses_digest = PosesDigest(dataset, s);
      sequences.push_back(std::move(s));
    }
  }
  const std::int64_t computed_ns = NowNs();
  ComputeChecksums(sequences, options);
  std::string fingerprint = std::string(kHeader) + "\n";
  for (const SequenceDepths& s : sequences) {
    SaveCache(s, computed_ns);
    fingerprint += SequenceLine(s);
  }
  // What else scoring reads: the split and intrinsics of the data, the hidden files.
  const auto add_file = [&fingerprint](const char* part, const fs::path& path) {
    Expected<std::string> text = ReadFile(path);
    fingerprint.append(part).append(" ").append(path.filename().string()).append(" ");
    fingerprint.append(text.ok() ? Sha256Hex(*text).substr(0, 32) : "-").append("\n");
  };
  add_file("data", dataset.root() / "metadata.json");
  add_file("data", dataset.root() / "intrinsics.txt");
  for (const char* name : {"test_gt.txt", "val_gt.txt", "stats.txt"}) {
    add_file("hidden", hidden_gt_dir / name);
  }
  return fingerprint;
}

std::string FingerprintDifferences(std::string_view here, std::string_view there) {
  if (here == there) return "";
  if (there.substr(0, kHeader.size()) != kHeader) {
    return "the recorded fingerprint is of another rio10 version (restart `rio10 serve` with "
           "this one to record it again)";
  }
  const std::map<std::string, std::string> ours = PartsOf(here), theirs = PartsOf(there);
  std::vector<std::string> differences;
  for (const auto& [key, fields] : ours) {
    const auto other = theirs.find(key);
    if (other == theirs.end()) {
      differences.push_back(key + ": only here");
      continue;
    }
    if (other->second == fields) continue;
    if (key.rfind("hidden ", 0) == 0 || key.rfind("data ", 0) == 0) {
      differences.push_back(key.substr(key.find(' ') + 1) + " differs");
      continue;
    }
    const std::string frames = FieldOf(fields, "frames"),
                      their_frames = FieldOf(other->second, "frames");
    if (frames != their_frames) {
      differences.push_back(key + ": " + frames + " frames here, " + their_frames + " there");
    } else if (FieldOf(fields, "list") != FieldOf(other->second, "list")) {
      differences.push_back(key + ": other frame numbers");
    }
    const std::string missing = FieldOf(fields, "missing"),
                      their_missing = FieldOf(other->second, "missing");
    if (missing != their_missing) {
      differences.push_back(key + ": " + missing + " depth maps missing or unreadable here, " +
                            their_missing + " there");
    } else if (frames == their_frames &&
               FieldOf(fields, "depth") != FieldOf(other->second, "depth")) {
      differences.push_back(key + ": depth maps differ");
    }
    if (frames == their_frames && FieldOf(fields, "poses") != FieldOf(other->second, "poses")) {
      differences.push_back(key + ": pose.txt files (the val ground truth) differ");
    }
  }
  for (const auto& [key, fields] : theirs) {
    if (ours.find(key) == ours.end()) differences.push_back(key + ": only there");
  }
  if (differences.empty()) return "the fingerprints differ";
  std::string joined;
  for (const std::string& d : differences) joined += (joined.empty() ? "" : "; ") + d;
  return joined;
}

}  // namespace rio10
