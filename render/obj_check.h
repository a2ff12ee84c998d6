// A line-level check of OBJ text before tinyobjloader parses it. tinyobjloader is lenient: a
// truncated file, a face line cut in half or a face index past the last vertex load without a
// word (a truncated mesh.obj would render as empty space). This check names the file, the line
// and the offending text for exactly those cases.
#pragma once

#include <string>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10 {

// Checks the `v`, `vt`, `vn` and `f` lines of an OBJ file (other statements are left to
// tinyobjloader):
//   v   3 to 7 numbers (x y z [w] or x y z r g b [a]);  vt  1 to 3 numbers;  vn  3 numbers;
//   f   at least 3 corners, all of one form (v, v/vt, v//vn or v/vt/vn), integer indices that
//       are not 0 and refer to an existing v / vt / vn line (negative = relative to the line);
// and that the file has at least one vertex and one face. Errors read
// "FILE: line N: what is wrong: 'the line'". `file` is the name used in messages.
Status CheckObjText(std::string_view text, const std::string& file);

}  // namespace rio10
