// Table cell formatting shared by report.html and the leaderboard pages.

// null/undefined -> "N/A"; integers as they are; other numbers with 4 significant digits
// (0.123456 -> "0.1235", 12.3456 -> "12.35"), large ones with one decimal; NaN/Inf as words.
export function formatCell(value) {
  if (value === null || value === undefined) return 'N/A';
  if (typeof value === 'boolean') return value ? 'yes' : 'no';
  if (typeof value === 'number') return formatNumber(value);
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

export function isNumericCell(value) {
  return typeof value === 'number' || value === null || value === undefined;
}
