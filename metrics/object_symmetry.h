// The symmetry codes of 3RScan.json rigid changes (docs/METRICS.md#object-re-localization) and what
// each means: the one place that maps the integer code to a symmetry. 3RScan documents only 0
// (none); 1-3 follow the order of Scan2CAD's labels and are this project's convention. Every
// symmetry is about the object's vertical (+Z, up) axis through its centre, in reference-scan
// coordinates.
#pragma once

#include <optional>
#include <string_view>

namespace rio10 {

enum class ObjectSymmetry {
  kNone = 0,        // one valid pose
  kTwoFold = 1,     // equal after a 180 degree turn about +Z
  kFourFold = 2,    // equal after every 90 degree turn about +Z
  kRotational = 3,  // equal after any turn about +Z: only the tilt of the up axis counts
};

// nullopt for codes other than 0-3.
inline std::optional<ObjectSymmetry> ObjectSymmetryFromCode(int code) {
  switch (code) {
    case 0:
      return ObjectSymmetry::kNone;
    case 1:
      return ObjectSymmetry::kTwoFold;
    case 2:
      return ObjectSymmetry::kFourFold;
    case 3:
      return ObjectSymmetry::kRotational;
    default:
      return std::nullopt;
  }
}

inline int ObjectSymmetryCode(ObjectSymmetry symmetry) { return static_cast<int>(symmetry); }

// Number of discrete equivalent turns about +Z (1, 2, 4); 0 for the continuous symmetry.
inline int ObjectSymmetryFoldCount(ObjectSymmetry symmetry) {
  switch (symmetry) {
    case ObjectSymmetry::kNone:
      return 1;
    case ObjectSymmetry::kTwoFold:
      return 2;
    case ObjectSymmetry::kFourFold:
      return 4;
    case ObjectSymmetry::kRotational:
      return 0;
  }
  return 1;
}

inline std::string_view ObjectSymmetryName(ObjectSymmetry symmetry) {
  switch (symmetry) {
    case ObjectSymmetry::kNone:
      return "none";
    case ObjectSymmetry::kTwoFold:
      return "two-fold";
    case ObjectSymmetry::kFourFold:
      return "four-fold";
    case ObjectSymmetry::kRotational:
      return "rotational";
  }
  return "none";
}

}  // namespace rio10
