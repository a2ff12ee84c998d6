// Per-frame scene-change measures of stats.txt (docs/METRICS.md): the renders of the scan's own
// mesh (I, D, S) against the renders of the reference mesh (I', D', S'), same pose and camera.
// Pure functions over equal-size images; the callers render (eval/stats/stats_pipeline.h).
#pragma once

#include "metrics/base/image.h"

namespace rio10 {

// NSSD = sum (I - I')^2 / sqrt(sum I^2 * sum I'^2) over all pixels and the 3 channels, clamped
// to [0, 1]: OpenCV's matchTemplate(image, templ, TM_SQDIFF_NORMED) for equal-size images,
// including its degenerate cases: if either image is all black (zero energy) the result is 1
// (OpenCV's value; a blank render means "no comparable view"). Computed exactly in integers
// and double (OpenCV's float result agrees to ~1e-6). Throws std::invalid_argument when the
// sizes differ (a broken caller).
double Nssd(ImageView<Rgb8> image, ImageView<Rgb8> templ);

// NCCOEFF = sum (I~ * I'~) / sqrt(sum I~^2 * sum I'~^2), where I~ = I minus its per-channel
// mean and the sums run over all pixels and channels: OpenCV TM_CCOEFF_NORMED for equal-size
// images (high = similar, in [-1, 1]). Degenerate cases as OpenCV (image = I, templ = I'):
// a constant templ gives 1; otherwise a (near-)constant image gives 0 (OpenCV's test:
// sum of squared deviations <= min(0.5, 10 * FLT_EPSILON * sum of squares)).
double Nccoeff(ImageView<Rgb8> image, ImageView<Rgb8> templ);

// Both of the above from one pass over the two images (what stats.txt needs), same values.
struct ColorChange {
  double nssd = 0, nccoeff = 0;
};
ColorChange NssdAndNccoeff(ImageView<Rgb8> image, ImageView<Rgb8> templ);

// SemanticChange: among the pixels where both instance images have an id (!= 0), the fraction
// whose ids differ, in [0, 1]. NaN when no pixel has an id in both: nothing was compared, so
// there is no value (stats.txt prints `nan`, and the frame is in no challenge filter).
double SemanticChange(ImageView<std::uint16_t> instance_ids, ImageView<std::uint16_t> ref_ids);

// GeometricChange: mean |D - D'| in millimetres over the pixels where both depths are valid
// (> 0). NaN when no pixel is valid in both (nothing was compared).
double GeometricChangeMm(DepthView depth_mm, DepthView ref_depth_mm);

namespace change_measures_internal {
// Tests only: cap the SIMD width of the kernels (0: SSE2, 1 or more: AVX2 where the CPU has it,
// -1 = detect).
void LimitSimdForTesting(int level);
}  // namespace change_measures_internal

}  // namespace rio10
