// librio10_core_verbs.so: the verbs over pose files, depth maps and tables (validate, eval,
// filters, pack-depth, retrieval): formats, dataset, metrics and scoring; no renderer, no
// OpenCV features, no server stack.
#define RIO10_IN_core(name, function) {name, function},
#include "server/cli/verb_module_entry.inc"
