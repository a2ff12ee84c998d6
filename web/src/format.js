// Number formatting shared by report.html and the leaderboard pages: one number of decimals
// per table column, so the numbers of a column line up (0.3038, not 0.3038039104766013).

// null/undefined -> "N/A"; numbers with `decimals` decimals when given (integers of an
// integer column as they are), else with 4 significant digits; NaN/Inf as words.
export function formatCell(value, decimals) {
  if (value === null || value === undefined) return 'N/A';
  if (typeof value === 'boolean') return value ? 'yes' : 'no';
  if (typeof value === 'number') return decimals === undefined ? formatNumber(value) : formatFixed(value, decimals);
  if (typeof value === 'string') return value;
  return JSON.stringify(value);
}

export function formatNumber(value) {
  if (Number.isNaN(value)) return 'NaN';
  if (!Number.isFinite(value)) return value > 0 ? 'inf' : '-inf';
  if (Number.isInteger(value)) return String(value);
  if (Math.abs(value) >= 1000) return value.toFixed(1);
  return String(Number(value.toPrecision(4)));
}

export function formatFixed(value, decimals) {
  if (Number.isNaN(value)) return 'NaN';
  if (!Number.isFinite(value)) return value > 0 ? 'inf' : '-inf';
  return value.toFixed(decimals);
}

// The decimals of a column of numbers: 0 when every number is an integer; 4 when every number
// is a fraction in [0, 1]; else 4 significant digits for the largest magnitude (12.34, 1.234,
// 0.01234), at least 1 decimal and at most 8.
export function columnDecimals(values) {
  const finite = values.filter((v) => typeof v === 'number' && Number.isFinite(v));
  if (finite.every((v) => Number.isInteger(v))) return 0;
  if (finite.every((v) => v >= 0 && v <= 1)) return 4;
  const largest = Math.max(...finite.map((v) => Math.abs(v)));
  if (largest === 0) return 4;
  return Math.min(8, Math.max(1, 3 - Math.floor(Math.log10(largest))));
}

export function isNumericCell(value) {
  return typeof value === 'number' || value === null || value === undefined;
}
