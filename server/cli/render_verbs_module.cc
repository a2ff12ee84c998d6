// librio10_render_verbs.so: the verbs that render or read meshes (synth, render, objects,
// stats): Embree, the mesh readers, OpenCV imgproc, Qhull.
#define RIO10_IN_render(name, function) {name, function},
#include "server/cli/verb_module_entry.inc"
