// The instance images of the object-aligned failures rendered from ROOT/models/seqXX_YY/labels.ply
// (docs/METRICS.md, "Object-aligned failures"): the SequenceInstanceRenderer that the leaderboard
// and the Python module inject (EvaluateOptions::instance_renderer). Its own file so that
// `rio10 eval`, which injects none, links no ray tracer.
#pragma once

#include <map>
#include <memory>

#include <Eigen/Geometry>

#include "eval/dataset/dataset.h"
#include "eval/scoring/object_aligned_failures.h"
#include "metrics/base/expected.h"
#include "render/mesh.h"

namespace rio10 {

// The renderer of `sequence`: the ids of its labels.ply by the label rule of render/mesh_io.h
// AttachLabels (its own triangles, or for a point list the ids transferred onto mesh.obj).
// Errors: an unreadable labels.ply or mesh.obj. An InstanceImageRenderer.
Expected<std::unique_ptr<SequenceInstanceRenderer>> RenderInstancesFromLabelsPly(
    const Dataset& dataset, SequenceId sequence);

namespace object_aligned_internal {
// Per instance id, the box of every vertex of a triangle of `rendered` (or of its labels mesh)
// with a corner of that id: a rendered pixel of the instance is a hit on such a triangle (the
// label rule takes the id of one corner of the hit triangle), so it lies inside the box.
std::map<int, Eigen::AlignedBox3d> InstanceBoxes(const Mesh& rendered);
}  // namespace object_aligned_internal

}  // namespace rio10
