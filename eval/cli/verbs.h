// The `rio10` verbs implemented in eval/ and submissions/. Each parses its own options
// (CLI11), checks paths, calls one library function and returns the exit code:
// 0 success, 1 the input is unusable or the job failed, 2 bad arguments.
#pragma once

namespace rio10 {

int RunSynth(int argc, char** argv);      // eval/cli/verb_synth.cc
int RunBaseline(int argc, char** argv);   // eval/cli/verb_baseline.cc
int RunRender(int argc, char** argv);     // eval/cli/verb_render.cc
int RunRetrieval(int argc, char** argv);  // eval/cli/verb_retrieval.cc
int RunObjects(int argc, char** argv);    // eval/cli/verb_objects.cc
int RunStats(int argc, char** argv);      // eval/cli/verb_stats.cc
int RunEval(int argc, char** argv);       // eval/cli/verb_eval.cc
int RunCompare(int argc, char** argv);    // eval/cli/verb_compare.cc
int RunFilters(int argc, char** argv);    // eval/cli/verb_filters.cc
int RunPackDepth(int argc, char** argv);  // eval/cli/verb_pack_depth.cc
int RunMerge(int argc, char** argv);      // eval/cli/verb_merge.cc
int RunSequences(int argc, char** argv);  // eval/cli/verb_sequences.cc

}  // namespace rio10
