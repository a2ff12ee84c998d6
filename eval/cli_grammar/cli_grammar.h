// The grammar every `rio10` verb follows (docs/CLI.md), written once: the exit codes, the
// options that several verbs share and how a parse error ends a verb. A verb declares its
// shared options with these helpers, so their names, defaults, allowed values and ranges are
// the same everywhere.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rio10::cli {

// The exit codes of every verb.
inline constexpr int kExitOk = 0;      // done (validate: the file is usable)
inline constexpr int kExitFailed = 1;  // an input is unusable or the work failed (a port in
                                       // use, a server that cannot be reached)
inline constexpr int kExitUsage = 2;   // a bad command line: unknown option, a value not
                                       // allowed or out of range, a named file that is missing

// Parses argv; nullopt to go on, else the exit code to return: kExitOk after --help,
// kExitUsage after printing what was wrong.
std::optional<int> Parse(CLI::App& app, int argc, char** argv);

// --quiet: no progress line, no notes, no summary; errors only (and what --json asks for).
CLI::Option* AddQuiet(CLI::App& app, bool& quiet);
// --json: the result as JSON on stdout instead of text; `what` names the document.
CLI::Option* AddJson(CLI::App& app, bool& json, const std::string& what);
// --split NAME, one of `allowed`, default val (the split every verb evaluates unless told).
CLI::Option* AddSplit(CLI::App& app, std::string& split,
                      const std::vector<std::string>& allowed = {"val", "test"},
                      const std::string& what = "the split");
// --convention NAME of a pose file: camera-to-world (default), world-to-camera or kapture.
CLI::Option* AddConvention(CLI::App& app, std::string& convention);
// --jobs N: threads, 0 = all cores, at most 1024.
CLI::Option* AddJobs(CLI::App& app, int& jobs);
// The pose-file positional, PRED, of eval, validate and submit.
CLI::Option* AddPoseFile(CLI::App& app, std::string& path, const std::string& what);

// --json of a verb whose result is a file it wrote (DIR/summary.json): prints the file on
// stdout; kExitOk, or kExitFailed after a message naming the verb and the file.
int PrintResultFile(std::string_view verb, const std::filesystem::path& path);

// The exit code of a verb whose --data ROOT did not open: a folder that does not exist is a
// bad argument (kExitUsage, like a missing file in every verb), one that exists but is no
// usable dataset is unusable input (kExitFailed).
int DatasetOpenExitCode(const std::filesystem::path& root);

// The name of `names` closest to `typed` (edit distance, at most a third of its length, or a
// name that starts with it), for "did you mean"; empty when none is close.
std::string ClosestName(std::string_view typed, const std::vector<std::string_view>& names);

}  // namespace rio10::cli
