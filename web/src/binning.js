// The change-correlation line (thesis Fig. 8.5) as the charts draw it: an average over frames,
// not over bins. Pure code (no DOM), tested under node by tests/browser/page_code_test.mjs.

// Frame-weighted average over the window of bins around each bin (numpy's 'same' alignment:
// bins i - floor(w/2) .. i + ceil(w/2) - 1); null where the window holds no frame with a value.
export function frameWeightedAverage(bins, window) {
  const before = Math.floor(window / 2);
  const after = window - before - 1;
  return bins.map((_, i) => {
    let frames = 0;
    let sum = 0;
    for (let j = Math.max(0, i - before); j <= Math.min(bins.length - 1, i + after); ++j) {
      const b = bins[j];
      if (b.frames > 0 && b.value !== null) {
        frames += b.frames;
        sum += b.frames * b.value;
      }
    }
    return frames > 0 ? sum / frames : null;
  });
}

