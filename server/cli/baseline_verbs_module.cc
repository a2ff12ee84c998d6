// librio10_baseline_verbs.so: `rio10 baseline` (OpenCV features2d and calib3d).
#define RIO10_IN_baseline(name, function) {name, function},
#include "server/cli/verb_module_entry.inc"
