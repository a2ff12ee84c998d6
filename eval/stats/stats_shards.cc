#include "eval/stats/stats_shards.h"

#include <xxhash.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <memory>
#include <system_error>
#include <unordered_set>

#include "eval/formats/stats_shard_file.h"
#include "eval/formats/stats_writer.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace fs = std::filesystem;
namespace {

std::string Xxh3(std::string_view bytes) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64,
                static_cast<std::uint64_t>(XXH3_64bits(bytes.data(), bytes.size())));
  return std::string("xxh3 ") + hex;
}

std::string RangeText(std::size_t begin, std::size_t end, std::size_t total) {
  return "frames [" + std::to_string(begin) + ", " + std::to_string(end) + ") of " +
         std::to_string(total);
}

std::string ShardText(int index, int count) {
  return std::to_string(index) + "/" + std::to_string(count);
}

// The frames of the selection in its order.
Expected<std::vector<FrameId>> SelectedFrames(const Dataset& dataset,
                                              const std::vector<SequenceId>& sequences) {
  std::vector<FrameId> all;
  for (const SequenceId sequence : sequences) {
    auto frames = dataset.ListFrames(sequence);
    if (!frames) return frames.error();
    all.insert(all.end(), frames->begin(), frames->end());
  }
  return all;
}

// "DIR/NAME SIZE" lines of the regular files in `dir` (relative to the dataset root), sorted.
Status ListFolder(const Dataset& dataset, const fs::path& dir, std::string& listing,
                  std::size_t& files) {
  const std::string relative = dir.lexically_relative(dataset.root()).generic_string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    listing += relative + " missing\n";
    return OkStatus();
  }
  std::vector<std::string> lines;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::uintmax_t size = it->file_size(ec);
    if (ec) break;
    lines.push_back(relative + "/" + it->path().filename().string() + " " + std::to_string(size) +
                    "\n");
  }
  if (ec) return Error{dir.string() + ": cannot list: " + ec.message()};
  std::sort(lines.begin(), lines.end());
  for (const std::string& line : lines) listing += line;
  files += lines.size();
  return OkStatus();
}

// The input lines of the fingerprint (eval/formats/stats_shard_file.h).
Expected<std::vector<std::pair<std::string, std::string>>> DescribeInputs(
    const Dataset& dataset, const std::vector<SequenceId>& sequences,
    const std::vector<FrameId>& frames, const StatsOptions& options) {
  std::vector<std::pair<std::string, std::string>> inputs;
  std::string selection;
  for (const SequenceId s : sequences) {
    if (!selection.empty()) selection += ' ';
    selection += s.ToString();
  }
  inputs.emplace_back("selection", selection);

  std::string frame_list;
  for (const FrameId& frame : frames) frame_list += frame.ToString() + "\n";
  inputs.emplace_back("frame-list",
                      Xxh3(frame_list) + " (" + std::to_string(frames.size()) + " frames)");

  std::vector<SequenceId> used = sequences;  // the query scans and their training scans
  for (const SequenceId s : sequences) {
    const SequenceId train = *dataset.benchmark().TrainOf(s);
    if (std::find(used.begin(), used.end(), train) == used.end()) used.push_back(train);
  }
  std::string listing;
  std::size_t files = 0;
  for (const SequenceId s : used) {
    auto k = dataset.IntrinsicsOf(s);
    if (!k) return k.error();
    char camera[200];
    std::snprintf(camera, sizeof camera, " intrinsics %.17g %.17g %.17g %.17g %d %d\n", k->fx,
                  k->fy, k->cx, k->cy, k->width_px, k->height_px);
    listing += s.ToString() + " train " + dataset.benchmark().TrainOf(s)->ToString() + camera;
    for (const fs::path& dir : {dataset.SequenceDir(s), dataset.ModelDir(s)}) {
      if (auto status = ListFolder(dataset, dir, listing, files); !status) return status.error();
    }
  }
  inputs.emplace_back("data",
                      Xxh3(listing) + " (names and sizes of " + std::to_string(files) + " files)");

  if (options.ground_truth) {
    auto truth = ReadFile(*options.ground_truth);
    if (!truth) return truth.error();
    inputs.emplace_back("ground-truth",
                        Xxh3(*truth) + " (" + std::to_string(truth->size()) + " bytes)");
  } else {
    inputs.emplace_back("ground-truth", "none");
  }
  return inputs;
}

std::string Fingerprint(const std::vector<std::pair<std::string, std::string>>& inputs) {
  std::string lines;
  for (const auto& [key, value] : inputs) lines += key + ": " + value + "\n";
  return Xxh3(lines).substr(5);
}

// What differs between the inputs of two headers ("" when nothing does).
std::string InputDifference(const StatsShardHeader& a, const StatsShardHeader& b) {
  std::string difference;
  const std::size_t n = std::max(a.inputs.size(), b.inputs.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto get = [i](const StatsShardHeader& h) {
      return i < h.inputs.size() ? h.inputs[i] : std::pair<std::string, std::string>{"-", "-"};
    };
    const auto x = get(a), y = get(b);
    if (x == y) continue;
    if (!difference.empty()) difference += "; ";
    difference += x.first == y.first ? x.first + " '" + x.second + "' vs '" + y.second + "'"
                                     : "input '" + x.first + "' vs '" + y.first + "'";
  }
  if (difference.empty() && a.fingerprint != b.fingerprint) {
    difference = "fingerprint " + a.fingerprint + " vs " + b.fingerprint;
  }
  return difference;
}

// An existing shard file or partial file of another shard or other inputs, named with what
// differs (StatsWriter refuses any other preamble too, without saying what changed).
Status CheckExistingShardFile(const fs::path& path, const StatsShardHeader& header) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return OkStatus();
  auto contents = ReadFile(path);
  if (!contents) return contents.error();
  const std::string_view preamble = StatsPreamble(*contents);
  if (preamble.empty()) return OkStatus();
  const auto found = ParseStatsShardHeader(preamble, path.string());
  if (!found) return OkStatus();
  std::string why = InputDifference(*found, header);
  if (found->index != header.index || found->count != header.count) {
    why = "it is shard " + ShardText(found->index, found->count) + ", not " +
          ShardText(header.index, header.count) + (why.empty() ? "" : "; " + why);
  }
  if (why.empty()) return OkStatus();
  return Error{path.string() + ": was computed from other inputs (" + why +
               "); remove it to start over, or choose another --out"};
}

}  // namespace

Expected<StatsShard> ParseStatsShard(std::string_view text) {
  const auto number = [](std::string_view digits, long& value) {
    if (digits.empty() || digits.size() > 7) return false;
    value = 0;
    for (const char c : digits) {
      if (c < '0' || c > '9') return false;
      value = value * 10 + (c - '0');
    }
    return true;
  };
  const std::size_t slash = text.find('/');
  long k = 0, n = 0;
  if (slash == std::string_view::npos || !number(text.substr(0, slash), k) ||
      !number(text.substr(slash + 1), n)) {
    return Error{"--shard '" + std::string(text) +
                 "': expected K/N, two whole numbers such as 0/8 (shard K of N, K from 0)"};
  }
  if (n < 1 || n > 1000000) {
    return Error{"--shard '" + std::string(text) + "': N must be 1 to 1000000"};
  }
  if (k >= n) {
    return Error{"--shard '" + std::string(text) + "': K counts from 0, so it must be 0 to " +
                 std::to_string(n - 1) + " (SLURM_ARRAY_TASK_ID of --array=0-" +
                 std::to_string(n - 1) + ", JOB_COMPLETION_INDEX)"};
  }
  return StatsShard{static_cast<int>(k), static_cast<int>(n)};
}

FrameRange ShardFrameRange(StatsShard shard, std::size_t total_frames) {
  const auto bound = [&](std::size_t k) {
    return static_cast<std::size_t>(static_cast<unsigned __int128>(k) * total_frames /
                                    static_cast<std::size_t>(shard.count));
  };
  return {bound(static_cast<std::size_t>(shard.index)),
          bound(static_cast<std::size_t>(shard.index) + 1)};
}

fs::path StatsShardPath(const fs::path& out_path, StatsShard shard) {
  const std::string tag =
      ".shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count);
  fs::path path = out_path;
  path.replace_filename(out_path.stem().string() + tag + out_path.extension().string());
  return path;
}

Expected<StatsShardSummary> ComputeStatsShard(const StatsOptions& options, StatsShard shard) {
  auto dataset = Dataset::Open(options.data_root);
  if (!dataset) return dataset.error();
  auto sequences = ResolveStatsSelection(*dataset, options.selection);
  if (!sequences) return sequences.error();
  auto frames = SelectedFrames(*dataset, *sequences);
  if (!frames) return frames.error();
  auto inputs = DescribeInputs(*dataset, *sequences, *frames, options);
  if (!inputs) return inputs.error();

  StatsShardSummary summary;
  summary.total_frames = frames->size();
  summary.range = ShardFrameRange(shard, frames->size());
  summary.shard_path = StatsShardPath(options.out_path, shard);
  StatsShardHeader header;
  header.index = shard.index;
  header.count = shard.count;
  header.begin = summary.range.begin;
  header.end = summary.range.end;
  header.total = frames->size();
  if (summary.range.size() > 0) {
    header.first_frame = (*frames)[summary.range.begin].ToString();
    header.last_frame = (*frames)[summary.range.end - 1].ToString();
  }
  header.inputs = std::move(*inputs);
  header.fingerprint = Fingerprint(header.inputs);
  for (const fs::path& path :
       {summary.shard_path, fs::path(summary.shard_path.string() + ".partial")}) {
    if (auto status = CheckExistingShardFile(path, header); !status) return status.error();
  }

  auto slice = std::make_shared<std::unordered_set<FrameId>>(
      frames->begin() + static_cast<std::ptrdiff_t>(summary.range.begin),
      frames->begin() + static_cast<std::ptrdiff_t>(summary.range.end));
  StatsOptions run = options;
  run.out_path = summary.shard_path;
  run.include_frame = [slice](const FrameId& frame) { return slice->count(frame) != 0; };
  run.file_preamble = FormatStatsShardHeader(header);
  auto stats = ComputeStatsFile(run);
  if (!stats) return stats.error();
  summary.stats = *stats;
  return summary;
}

Expected<StatsMergeSummary> MergeStatsShards(const StatsMergeOptions& options) {
  if (options.shard_paths.empty()) return Error{"no shard file given"};
  std::vector<StatsShardFile> files;
  std::vector<fs::path> seen;
  for (const fs::path& path : options.shard_paths) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(path, ec);
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (seen[i] == canonical) {
        return Error{path.string() +
                     " is given twice (overlap: " + options.shard_paths[i].string() + ")"};
      }
    }
    if (canonical == fs::weakly_canonical(options.out_path, ec)) {
      return Error{path.string() + " is a shard file and the --out file: merge into another file"};
    }
    seen.push_back(canonical);
    auto file = ReadStatsShardFile(path);
    if (!file) return file.error();
    files.push_back(std::move(*file));
  }

  const StatsShardFile& first = files.front();
  const int count = first.header.count;
  std::vector<const StatsShardFile*> by_index(static_cast<std::size_t>(count), nullptr);
  for (const StatsShardFile& file : files) {
    const StatsShardHeader& h = file.header;
    if (h.count != count) {
      return Error{file.path.string() + " is shard " + ShardText(h.index, h.count) + " but " +
                   first.path.string() + " is shard " + ShardText(first.header.index, count) +
                   ": the shards of one run share N"};
    }
    if (const std::string why = InputDifference(first.header, h); !why.empty()) {
      return Error{first.path.string() + " and " + file.path.string() +
                   " were computed from different inputs (" + why +
                   "); merge only the shards of one run"};
    }
    const StatsShardFile*& slot = by_index[static_cast<std::size_t>(h.index)];
    if (slot != nullptr) {
      return Error{"overlap: " + slot->path.string() + " and " + file.path.string() +
                   " are both shard " + ShardText(h.index, count)};
    }
    slot = &file;
    const FrameRange expected = ShardFrameRange({h.index, count}, h.total);
    if (h.begin != expected.begin || h.end != expected.end) {
      return Error{file.path.string() + ": " + RangeText(h.begin, h.end, h.total) +
                   " are not those of shard " + ShardText(h.index, count) + " (" +
                   RangeText(expected.begin, expected.end, h.total) + ")"};
    }
    const auto has = [&](const std::string& frame) {
      const auto id = ParseFrameId(frame);
      return id && file.rows.count(*id) != 0;
    };
    if (file.rows.size() != expected.size() ||
        (expected.size() > 0 && (!has(h.first_frame) || !has(h.last_frame)))) {
      return Error{file.path.string() + ": holds " + std::to_string(file.rows.size()) +
                   " rows, but shard " + ShardText(h.index, count) + " is " +
                   RangeText(h.begin, h.end, h.total) + " (" + h.first_frame + " .. " +
                   h.last_frame + ")"};
    }
  }

  StatsMergeSummary summary;
  summary.shards = files.size();
  summary.count = static_cast<std::size_t>(count);
  summary.total_frames = first.header.total;
  std::string missing_text;
  for (int k = 0; k < count; ++k) {
    if (by_index[static_cast<std::size_t>(k)] != nullptr) continue;
    summary.missing.push_back(k);
    if (summary.missing.size() <= 8) {
      const FrameRange range = ShardFrameRange({k, count}, summary.total_frames);
      if (!missing_text.empty()) missing_text += ", ";
      missing_text += ShardText(k, count) + " (" +
                      RangeText(range.begin, range.end, summary.total_frames) + ")";
    }
  }
  if (summary.missing.size() > 8) {
    missing_text += " and " + std::to_string(summary.missing.size() - 8) + " more";
  }
  if (!summary.missing.empty() && !options.allow_gaps) {
    return Error{"missing " + std::to_string(summary.missing.size()) + " of " +
                 std::to_string(count) + " shards: " + missing_text +
                 "; compute them (rio10 stats --shard K/N) or pass --allow-gaps"};
  }

  std::map<FrameId, std::string> rows;
  std::map<FrameId, const StatsShardFile*> source;
  for (const StatsShardFile* file : by_index) {
    if (file == nullptr) continue;
    for (const auto& [frame, line] : file->rows) {
      if (const auto [it, inserted] = source.emplace(frame, file); !inserted) {
        return Error{"overlap: " + frame.ToString() + " is in " + it->second->path.string() +
                     " and " + file->path.string()};
      }
      rows.emplace(frame, line);
    }
  }
  if (auto status = WriteFileAtomically(options.out_path, StatsFileText({}, rows)); !status) {
    return status.error();
  }
  summary.frames = rows.size();
  return summary;
}

}  // namespace rio10
