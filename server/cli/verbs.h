// The `rio10` verbs implemented in server/ (see eval/cli/verbs.h for the conventions).
#pragma once

namespace rio10 {

// `rio10 serve --data ROOT --hidden-gt DIR --db FILE --store DIR [--host --port --workers N]`
int RunServe(int argc, char** argv);
// `rio10 worker --db FILE --data ROOT --hidden-gt DIR --store DIR [--threads N]`
int RunWorker(int argc, char** argv);
// `rio10 admin --db FILE add-user NAME | reset-token NAME | disable NAME | set-password NAME |
// list`
int RunAdmin(int argc, char** argv);
// `rio10 submit --server URL --token TOKEN [--split test] --method NAME PRED.txt`
int RunSubmit(int argc, char** argv);
// `rio10 demo [--dir DIR]`: synthetic world, baselines, stats, reports, local leaderboard
int RunDemo(int argc, char** argv);

}  // namespace rio10
