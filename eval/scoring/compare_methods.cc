#include "eval/scoring/compare_methods.h"

#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <initializer_list>
#include <string_view>
#include <system_error>

#include "eval/scoring/compare_report.h"
#include "eval/scoring/evaluate_pose_file.h"
#include "eval/scoring/report_html.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Joins the parts (GCC 12 raises a false -Wrestrict on `"literal" + string` chains at -O3).
std::string Cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (const std::string_view p : parts) out += p;
  return out;
}

constexpr const char* kManifest = "compare.json";
// The files of an eval output folder, copied into methods/NAME/ when reused.
constexpr const char* kEvalOutputs[] = {"summary.json", "errors.txt", "summary.txt", "report.html"};

bool EndsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

// a.txt, a.txt.gz -> a; other files keep their stem.
std::string FileStem(const fs::path& file) {
  std::string name = file.filename().string();
  if (EndsWith(name, ".gz")) name.resize(name.size() - 3);
  if (EndsWith(name, ".txt")) name.resize(name.size() - 4);
  return name.empty() ? file.filename().string() : name;
}

bool IsEvalOutput(const fs::path& folder) {
  std::error_code ec;
  return fs::is_regular_file(folder / "summary.json", ec);
}

std::string FolderName(const fs::path& folder) {
  fs::path name = folder.filename();
  if (name.empty()) name = folder.parent_path().filename();  // "out/a/"
  return name.string();
}

Expected<std::vector<MethodInput>> MethodsInFolder(const fs::path& folder) {
  std::vector<fs::path> entries;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    entries.push_back(e.path());
  if (ec) return Error{folder.string() + ": cannot list the folder: " + ec.message()};
  std::sort(entries.begin(), entries.end());
  std::vector<MethodInput> methods;
  for (const fs::path& p : entries) {
    const std::string name = p.filename().string();
    if (name.empty() || name[0] == '.') continue;
    if (fs::is_directory(p, ec)) {
      if (IsEvalOutput(p)) methods.push_back({name, p, true});
    } else if (fs::is_regular_file(p, ec) &&
               (EndsWith(name, ".txt") || EndsWith(name, ".txt.gz"))) {
      methods.push_back({FileStem(p), p, false});
    }
  }
  if (methods.empty()) {
    return Error{folder.string() +
                 ": no methods in the folder (prediction files *.txt, *.txt.gz, or `rio10 eval` "
                 "output folders holding summary.json)"};
  }
  return methods;
}

Status CheckName(const std::string& name, const fs::path& source) {
  const bool control = std::any_of(name.begin(), name.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      control) {
    return Error{std::string("the method name '") + name + "' (" + source.string() +
                 ") cannot name a folder: give another with --name"};
  }
  return OkStatus();
}

// A summary.json of an earlier `rio10 eval`, checked against the split compared.
Status ReadReusedSummary(const MethodInput& input, Split split, ComparedMethod& out) {
  const fs::path file = input.path / "summary.json";
  Expected<std::string> bytes = ReadFile(file);
  if (!bytes) return bytes.error();
  json summary = json::parse(*bytes, nullptr, /*allow_exceptions=*/false);
  if (summary.is_discarded() || !summary.is_object()) {
    return Error{file.string() + ": not a JSON object (a summary.json of `rio10 eval`)"};
  }
  if (summary.value("schema", std::string()) != "rio10.summary/1") {
    return Error{file.string() + ": schema " + summary.value("schema", json(nullptr)).dump() +
                 ", expected \"rio10.summary/1\" (a summary.json of `rio10 eval`)"};
  }
  const std::string its_split = summary.value("split", std::string());
  if (its_split != SplitName(split)) {
    return Error{file.string() + ": scores the " + its_split + " split, comparing " +
                 std::string(SplitName(split)) + ": run `rio10 eval --split " +
                 std::string(SplitName(split)) + "` for it or compare its own split"};
  }
  out.summary = std::move(summary);
  out.reused_summary_bytes = std::move(*bytes);
  return OkStatus();
}

json Manifest(const std::vector<ComparedMethod>& methods) {
  json list = json::array();
  for (const ComparedMethod& m : methods) {
    list.push_back({{"name", m.input.name},
                    {"source", m.input.path.string()},
                    {"reused_eval_output", m.input.reuses_eval_output}});
  }
  const json split =
      methods.empty() ? json(nullptr) : methods.front().summary.value("split", json(nullptr));
  return {{"schema", "rio10.compare/1"}, {"split", split}, {"methods", list}};
}

Status WriteTable(const fs::path& dir, const std::string& stem, const ComparisonTable& table) {
  if (auto s = WriteFileAtomically(dir / (stem + ".tex"), table.tex); !s) return s;
  if (auto s = WriteFileAtomically(dir / (stem + ".csv"), table.csv); !s) return s;
  return WriteFileAtomically(dir / (stem + ".md"), table.md);
}

Status WriteMethodFolder(const ComparedMethod& m, const fs::path& dir) {
  if (m.scored) return WriteEvaluationOutputs(*m.scored, dir);
  if (auto s = WriteFileAtomically(dir / "summary.json", m.reused_summary_bytes); !s) return s;
  for (const char* name : kEvalOutputs) {
    const fs::path from = m.input.path / name;
    std::error_code ec;
    if (std::string(name) == "summary.json" || !fs::is_regular_file(from, ec)) continue;
    Expected<std::string> bytes = ReadFile(from);
    if (!bytes) return bytes.error();
    if (auto s = WriteFileAtomically(dir / name, *bytes); !s) return s;
  }
  return OkStatus();
}

// A new empty folder beside `target` that no other process uses.
Expected<fs::path> CreateSiblingFolder(const fs::path& target, const std::string& what) {
  const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) return Error{parent.string() + ": cannot create the folder: " + ec.message()};
  Expected<TempFile> temp = CreateTempFile(parent, Cat({".", FolderName(target), ".", what}));
  if (!temp) return temp.error();
  ::close(temp->fd);
  const fs::path folder = temp->path.string() + ".d";
  const bool created = fs::create_directory(folder, ec);
  fs::remove(temp->path, ec);
  if (!created) return Error{folder.string() + ": cannot create the folder"};
  return folder;
}

}  // namespace

Expected<std::vector<MethodInput>> ResolveMethodInputs(const std::vector<fs::path>& preds,
                                                       const std::vector<std::string>& names) {
  std::vector<MethodInput> methods;
  for (const fs::path& p : preds) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      if (IsEvalOutput(p)) {
        methods.push_back({FolderName(p), p, true});
        continue;
      }
      auto in_folder = MethodsInFolder(p);
      if (!in_folder) return in_folder.error();
      methods.insert(methods.end(), in_folder->begin(), in_folder->end());
    } else if (p.filename() == "summary.json" && fs::is_regular_file(p, ec)) {
      const fs::path folder = p.has_parent_path() ? p.parent_path() : fs::path(".");
      methods.push_back({FolderName(fs::absolute(folder, ec)), folder, true});
    } else if (fs::exists(p, ec)) {
      methods.push_back({FileStem(p), p, false});
    } else {
      return Error{p.string() + ": no such file or folder"};
    }
  }
  if (!names.empty()) {
    if (names.size() != methods.size()) {
      std::string listed;
      for (const MethodInput& m : methods) listed += Cat({"\n  ", m.path.string()});
      return Error{std::to_string(names.size()) + " --name for " + std::to_string(methods.size()) +
                   " methods (one --name per method, in this order):" + listed};
    }
    for (std::size_t k = 0; k < names.size(); ++k) methods[k].name = names[k];
  }
  for (std::size_t k = 0; k < methods.size(); ++k) {
    if (auto s = CheckName(methods[k].name, methods[k].path); !s) return s.error();
    for (std::size_t j = 0; j < k; ++j) {
      if (methods[j].name == methods[k].name) {
        return Error{std::string("two methods are named '") + methods[k].name + "' (" +
                     methods[j].path.string() + " and " + methods[k].path.string() +
                     "): give each its own name with --name, in PRED order"};
      }
    }
  }
  return methods;
}

Expected<std::vector<ComparedMethod>> CompareMethods(const Dataset& dataset,
                                                     const std::vector<MethodInput>& inputs,
                                                     const PoseFileOptions& parse_options,
                                                     const EvaluateOptions& options,
                                                     const std::string& verb) {
  std::vector<ComparedMethod> methods(inputs.size());
  std::vector<PoseFile> files;
  std::vector<std::size_t> scored;  // method index of each file
  files.reserve(inputs.size());
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    methods[k].input = inputs[k];
    if (inputs[k].reuses_eval_output) {
      if (auto s = ReadReusedSummary(inputs[k], options.split, methods[k]); !s) return s.error();
      if (options.stats_file && !methods[k].summary.value("filters", json()).is_array()) {
        std::fprintf(stderr,
                     "%s: warning: %s: scored without --stats: no challenge filters or change "
                     "correlation for '%s' (run `rio10 eval --stats` for it)\n",
                     verb.c_str(), (inputs[k].path / "summary.json").c_str(),
                     inputs[k].name.c_str());
      }
      continue;
    }
    Expected<PoseFile> file =
        ReadPredictionFile(dataset, inputs[k].path, parse_options, options.split);
    if (!file) return file.error();
    files.push_back(std::move(*file));
    scored.push_back(k);
  }
  if (files.empty()) return methods;
  std::vector<const PoseFile*> pointers;
  for (const PoseFile& f : files) pointers.push_back(&f);
  Expected<std::vector<EvaluationResult>> results = EvaluateEach(dataset, pointers, options);
  if (!results) return results.error();
  for (std::size_t i = 0; i < files.size(); ++i) {
    ComparedMethod& m = methods[scored[i]];
    PrintEvaluationWarnings((*results)[i], files[i], options, verb);
    m.summary = (*results)[i].summary;
    m.scored = std::move((*results)[i]);
  }
  return methods;
}

std::vector<MethodSummary> SummariesOf(const std::vector<ComparedMethod>& methods) {
  std::vector<MethodSummary> summaries;
  for (const ComparedMethod& m : methods) summaries.push_back({m.input.name, m.summary});
  return summaries;
}

Status CheckComparisonFolder(const fs::path& out_dir) {
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return OkStatus();
  if (!fs::is_directory(out_dir, ec)) {
    return Error{out_dir.string() + ": exists and is not a folder"};
  }
  if (fs::is_empty(out_dir, ec) || fs::is_regular_file(out_dir / kManifest, ec)) return OkStatus();
  return Error{out_dir.string() +
               ": exists and is not an earlier `rio10 compare` output (no compare.json), so it is "
               "not replaced: choose a new --out"};
}

Status WriteComparison(const std::vector<ComparedMethod>& methods, const fs::path& out_dir) {
  if (auto s = CheckComparisonFolder(out_dir); !s) return s;
  Expected<fs::path> temp = CreateSiblingFolder(out_dir, "compare");
  if (!temp) return temp.error();
  const fs::path& dir = *temp;
  std::error_code ec;
  auto fail = [&](const Status& s) {
    fs::remove_all(dir, ec);
    return s;
  };
  const std::vector<MethodSummary> summaries = SummariesOf(methods);
  for (const ComparedMethod& m : methods) {
    if (auto s = WriteMethodFolder(m, dir / "methods" / m.input.name); !s) return fail(s);
  }
  if (auto s = WriteTable(dir, "table", MetricsComparisonTable(summaries)); !s) return fail(s);
  const bool any_filters = std::any_of(methods.begin(), methods.end(), [](const ComparedMethod& m) {
    return m.summary.contains("filters") && m.summary["filters"].is_array();
  });
  if (any_filters) {
    if (auto s = WriteTable(dir, "filters", FiltersComparisonTable(summaries)); !s) return fail(s);
  }
  const bool any_aligned = std::any_of(methods.begin(), methods.end(), [](const ComparedMethod& m) {
    return m.summary.contains("object_aligned") && m.summary["object_aligned"].is_object();
  });
  if (any_aligned) {
    if (auto s = WriteTable(dir, "object_aligned", ObjectAlignedComparisonTable(summaries)); !s) {
      return fail(s);
    }
  }
  if (auto s = WriteReportHtml(dir / "report.html", ComparisonReportDocument(summaries)); !s) {
    return fail(s);
  }
  if (auto s = WriteFileAtomically(dir / kManifest, Manifest(methods).dump(1) + "\n"); !s) {
    return fail(s);
  }
  // An earlier output moves aside first (a folder cannot be renamed onto a non-empty one).
  fs::path aside;
  if (fs::exists(out_dir, ec)) {
    Expected<fs::path> old = CreateSiblingFolder(out_dir, "old");
    if (!old) return fail(old.error());
    fs::remove(*old, ec);
    fs::rename(out_dir, *old, ec);
    if (ec)
      return fail(
          Error{out_dir.string() + ": cannot move the earlier output aside: " + ec.message()});
    aside = *old;
  }
  fs::rename(dir, out_dir, ec);
  if (ec) {
    const std::string message = ec.message();
    if (!aside.empty()) fs::rename(aside, out_dir, ec);
    return fail(Error{out_dir.string() + ": cannot rename the output into place: " + message});
  }
  if (!aside.empty()) fs::remove_all(aside, ec);
  return OkStatus();
}

}  // namespace rio10
