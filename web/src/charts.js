// The shared chart code of report.html and the leaderboard pages: one chart spec (the "chart"
// object of a report document, docs/FORMATS.md "Report documents") drawn with Chart.js on a
// canvas. No animation, so a chart is fully drawn when renderChart returns.
//
//   line: {kind: "line", title?, x_label?, y_label?, x_min?, x_max?, y_min?, y_max?,
//          series: [{name, x: [numbers], y: [numbers or null], color?}]}
//          x_markers?: [{x, label}]}  (dashed vertical lines, e.g. the DCRE thresholds)
//   bar:  {kind: "bar", title?, x_label?, y_label?, y_min?, y_max?, value_decimals?,
//          categories: [strings], series: [{name, values: [numbers or null], notes?, color?}]}
//         Every bar is labelled with its value (fixed decimals), a null one with its note or N/A.
//   binned: {kind: "binned", title?, x_label?, y_label?, x_min?, x_max?, y_min?, y_max?, window?,
//          bins: [{lo, hi, frames, value: number or null}], point_name?, average_name?}
//         A point per bin that has frames and a value (at the bin centre), and a line: the
//         average over the frames of `window` neighbouring bins (each bin weighted by its frame
//         count, bins without frames or value add nothing). The x axis spans the bins with frames.
//         Several methods: series: [{name, bins, color?}] instead of bins, each drawn as its
//         points and average line in its colour (the legend names the lines).
// Without y_min/y_max, a y axis whose values all lie in [0, 1] is drawn as 0..1 (fractions);
// an x axis without bounds fits the data.
import { frameWeightedAverage } from './binning.js';
import { formatFixed } from './format.js';
import {
  BarController,
  BarElement,
  CategoryScale,
  Chart,
  Decimation,
  Legend,
  LineController,
  LineElement,
  LinearScale,
  PointElement,
  Title,
  Tooltip,
} from 'chart.js';

Chart.register(
  BarController,
  BarElement,
  CategoryScale,
  Decimation,
  Legend,
  LineController,
  LineElement,
  LinearScale,
  PointElement,
  Title,
  Tooltip,
);
// Drawn by the plugins below: vertical marker lines and bar value labels.
const MARKER_COLOR = '#5f6368';
Chart.defaults.font.family =
  'system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", Arial, sans-serif';
Chart.defaults.color = '#333';

// Okabe-Ito colours (distinguishable with colour-vision deficiencies), then a few extra.
export const PALETTE = [
  '#0072B2',
  '#D55E00',
  '#009E73',
  '#CC79A7',
  '#E69F00',
  '#56B4E9',
  '#000000',
  '#999999',
  '#8C564B',
  '#7F3C8D',
];

// Lines with more points than this are decimated (min-max, shape preserving) when drawn.
const DECIMATION_THRESHOLD = 2000;

export class ChartSpecError extends Error {}

function isFiniteNumber(value) {
  return typeof value === 'number' && Number.isFinite(value);
}

function optionalNumber(spec, key) {
  const value = spec[key];
  if (value === undefined || value === null) return undefined;
  if (!isFiniteNumber(value)) throw new ChartSpecError(`"${key}" must be a number`);
  return value;
}

function optionalString(spec, key) {
  const value = spec[key];
  if (value === undefined || value === null) return '';
  return String(value);
}

function seriesList(spec) {
  if (!Array.isArray(spec.series)) throw new ChartSpecError('"series" must be a list');
  return spec.series.map((series, index) => {
    if (series === null || typeof series !== 'object') {
      throw new ChartSpecError(`series ${index + 1} is not an object`);
    }
    const name = series.name === undefined || series.name === null ? `series ${index + 1}` : String(series.name);
    const color = typeof series.color === 'string' ? series.color : PALETTE[index % PALETTE.length];
    return { ...series, name, color };
  });
}

function numberOrNull(value) {
  return isFiniteNumber(value) ? value : null;
}

// The given bounds; for y axes without bounds 0..1 when every value is a fraction.
function axisBounds(spec, axis, values) {
  const min = optionalNumber(spec, `${axis}_min`);
  const max = optionalNumber(spec, `${axis}_max`);
  if (min !== undefined || max !== undefined || axis !== 'y') return { min, max };
  const finite = values.filter(isFiniteNumber);
  if (finite.length > 0 && finite.every((v) => v >= 0 && v <= 1)) return { min: 0, max: 1 };
  return {};
}

function axisTitle(text) {
  return { display: text !== '', text, font: { weight: 'bold' } };
}

function lineConfig(spec) {
  const series = seriesList(spec);
  const datasets = series.map((s) => {
    if (!Array.isArray(s.x) || !Array.isArray(s.y)) {
      throw new ChartSpecError(`series "${s.name}": "x" and "y" must be lists`);
    }
    if (s.x.length !== s.y.length) {
      throw new ChartSpecError(
        `series "${s.name}": ${s.x.length} x values but ${s.y.length} y values`,
      );
    }
    const data = [];
    for (let i = 0; i < s.x.length; ++i) {
      if (isFiniteNumber(s.x[i])) data.push({ x: s.x[i], y: numberOrNull(s.y[i]) });
    }
    data.sort((a, b) => a.x - b.x);  // decimation and the linear x axis want ascending x
    return {
      label: s.name,
      data,
      parsing: false,
      normalized: true,
      borderColor: s.color,
      backgroundColor: s.color,
      borderWidth: 2,
      pointRadius: data.length > 50 ? 0 : 2,
      pointHoverRadius: 4,
      spanGaps: false,
      stepped: spec.stepped === true ? 'after' : false,
    };
  });
  const xs = datasets.flatMap((d) => d.data.map((p) => p.x));
  const ys = datasets.flatMap((d) => d.data.map((p) => p.y));
  return {
    type: 'line',
    data: { datasets },
    plugins: [markerPlugin(markerList(spec))],
    options: {
      scales: {
        x: {
          type: 'linear',
          ...axisBounds(spec, 'x', xs),
          title: axisTitle(optionalString(spec, 'x_label')),
        },
        y: {
          type: 'linear',
          ...axisBounds(spec, 'y', ys),
          title: axisTitle(optionalString(spec, 'y_label')),
        },
      },
      interaction: { mode: 'nearest', axis: 'x', intersect: false },
      plugins: {
        decimation: {
          enabled: true,
          algorithm: 'min-max',
          threshold: DECIMATION_THRESHOLD,
        },
      },
    },
  };
}

function markerList(spec) {
  if (spec.x_markers === undefined || spec.x_markers === null) return [];
  if (!Array.isArray(spec.x_markers)) throw new ChartSpecError('"x_markers" must be a list');
  return spec.x_markers.map((m, index) => {
    if (m === null || typeof m !== 'object' || !isFiniteNumber(m.x)) {
      throw new ChartSpecError(`x_markers ${index + 1}: needs a number "x"`);
    }
    return { x: m.x, label: optionalString(m, 'label') };
  });
}

// Dashed vertical lines across the plot area, labelled at the top.
function markerPlugin(markers) {
  return {
    id: 'rio10Markers',
    afterDatasetsDraw(chart) {
      const { ctx, chartArea, scales } = chart;
      ctx.save();
      ctx.strokeStyle = MARKER_COLOR;
      ctx.fillStyle = MARKER_COLOR;
      ctx.lineWidth = 1;
      ctx.setLineDash([5, 4]);
      ctx.font = `12px ${Chart.defaults.font.family}`;
      ctx.textAlign = 'left';
      ctx.textBaseline = 'top';
      markers.forEach((m, i) => {
        const x = scales.x.getPixelForValue(m.x);
        if (!(x >= chartArea.left && x <= chartArea.right)) return;
        ctx.beginPath();
        ctx.moveTo(x, chartArea.top);
        ctx.lineTo(x, chartArea.bottom);
        ctx.stroke();
        if (m.label !== '') ctx.fillText(m.label, x + 4, chartArea.top + 4 + 16 * i);
      });
      ctx.restore();
    },
  };
}

// The value of every bar (a zero bar is otherwise invisible): inside the top of a tall bar in
// white, above a short one; a null bar's note (or N/A) written upwards from the axis, so it
// fits a narrow category.
const BAR_LABEL_INSIDE_PX = 20;

function barLabelPlugin(decimals, notes) {
  return {
    id: 'rio10BarLabels',
    afterDatasetsDraw(chart) {
      const { ctx, chartArea } = chart;
      ctx.save();
      ctx.font = `12px ${Chart.defaults.font.family}`;
      chart.data.datasets.forEach((dataset, d) => {
        const meta = chart.getDatasetMeta(d);
        if (meta.hidden) return;
        meta.data.forEach((bar, i) => {
          const value = dataset.data[i];
          if (value === null) {
            ctx.save();
            ctx.translate(bar.x, chartArea.bottom - 4);
            ctx.rotate(-Math.PI / 2);
            ctx.fillStyle = MARKER_COLOR;
            ctx.textAlign = 'left';
            ctx.textBaseline = 'middle';
            ctx.fillText(notes[d][i] ?? 'N/A', 0, 0);
            ctx.restore();
            return;
          }
          const text = formatFixed(value, decimals);
          const inside = bar.base - bar.y >= BAR_LABEL_INSIDE_PX + (ctx.measureText(text).width > bar.width - 2 ? 20 : 0);
          ctx.fillStyle = inside ? '#fff' : '#1d1d1f';
          if (ctx.measureText(text).width <= bar.width - 2) {
            ctx.textAlign = 'center';
            ctx.textBaseline = inside ? 'top' : 'bottom';
            ctx.fillText(text, bar.x, inside ? bar.y + 3 : bar.y - 2);
            return;
          }
          // Narrow bars: the label runs upwards (inside from the top, or above the bar).
          ctx.save();
          ctx.translate(bar.x, inside ? bar.y + 3 : bar.y - 2);
          ctx.rotate(-Math.PI / 2);
          ctx.textAlign = inside ? 'right' : 'left';
          ctx.textBaseline = 'middle';
          ctx.fillText(text, 0, 0);
          ctx.restore();
        });
      });
      ctx.restore();
    },
  };
}

function barConfig(spec) {
  if (!Array.isArray(spec.categories)) throw new ChartSpecError('"categories" must be a list');
  const labels = spec.categories.map((c) => String(c));
  const series = seriesList(spec);
  const datasets = series.map((s) => {
    if (!Array.isArray(s.values)) throw new ChartSpecError(`series "${s.name}": "values" must be a list`);
    if (s.values.length !== labels.length) {
      throw new ChartSpecError(
        `series "${s.name}": ${s.values.length} values for ${labels.length} categories`,
      );
    }
    if (s.notes !== undefined && !Array.isArray(s.notes)) {
      throw new ChartSpecError(`series "${s.name}": "notes" must be a list`);
    }
    return {
      label: s.name,
      data: s.values.map(numberOrNull),
      notes: Array.isArray(s.notes) ? s.notes.map((n) => (n === null || n === undefined ? undefined : String(n))) : [],
      backgroundColor: s.color,
      borderColor: s.color,
      borderWidth: 1,
    };
  });
  const values = datasets.flatMap((d) => d.data);
  const bounds = axisBounds(spec, 'y', values);
  const decimals = optionalNumber(spec, 'value_decimals') ?? 3;
  const notes = datasets.map((d) => d.notes);
  for (const d of datasets) delete d.notes;
  return {
    type: 'bar',
    data: { labels, datasets },
    plugins: [barLabelPlugin(decimals, notes)],
    options: {
      scales: {
        x: { type: 'category', title: axisTitle(optionalString(spec, 'x_label')) },
        y: {
          type: 'linear',
          beginAtZero: true,
          ...bounds,
          title: axisTitle(optionalString(spec, 'y_label')),
        },
      },
      interaction: { mode: 'index', intersect: false },
    },
  };
}

function binList(spec) {
  if (!Array.isArray(spec.bins)) throw new ChartSpecError('"bins" must be a list');
  return spec.bins.map((b, index) => {
    if (b === null || typeof b !== 'object' || !isFiniteNumber(b.lo) || !isFiniteNumber(b.hi)) {
      throw new ChartSpecError(`bin ${index + 1}: needs numbers "lo" and "hi"`);
    }
    const frames = isFiniteNumber(b.frames) && b.frames > 0 ? b.frames : 0;
    return { lo: b.lo, hi: b.hi, frames, value: numberOrNull(b.value) };
  });
}

// One series of bins per method: each method's points and average line in its colour.
function binnedSeriesConfig(spec) {
  const window = optionalNumber(spec, 'window') ?? 10;
  if (!Number.isInteger(window) || window < 1) throw new ChartSpecError('"window" must be a positive integer');
  const centre = (b) => (b.lo + b.hi) / 2;
  const series = seriesList(spec).map((s) => ({ ...s, bins: binList(s) }));
  const filled = series.flatMap((s) => s.bins.filter((b) => b.frames > 0));
  const x = {
    min: optionalNumber(spec, 'x_min') ?? (filled.length > 0 ? Math.min(...filled.map((b) => b.lo)) : undefined),
    max: optionalNumber(spec, 'x_max') ?? (filled.length > 0 ? Math.max(...filled.map((b) => b.hi)) : undefined),
  };
  const inRange = (p) => (x.min === undefined || p.x >= x.min) && (x.max === undefined || p.x <= x.max);
  const datasets = series.flatMap((s) => {
    const average = frameWeightedAverage(s.bins, window);
    const points = s.bins.filter((b) => b.frames > 0 && b.value !== null).map((b) => ({ x: centre(b), y: b.value }));
    const line = s.bins.map((b, i) => ({ x: centre(b), y: average[i] })).filter(inRange);
    return [
      { label: s.name, data: line, parsing: false, borderColor: s.color, backgroundColor: s.color, borderWidth: 2, pointRadius: 0, pointHoverRadius: 3, spanGaps: false },
      { label: `${s.name} per bin`, rio10PerBin: true, data: points, parsing: false, showLine: false, borderColor: s.color, backgroundColor: s.color, pointRadius: 2, pointHoverRadius: 4, clip: false },
    ];
  });
  const ys = datasets.flatMap((d) => d.data.map((p) => p.y));
  return {
    type: 'line',
    data: { datasets },
    options: {
      scales: {
        x: { type: 'linear', ...x, ticks: { includeBounds: false }, title: axisTitle(optionalString(spec, 'x_label')) },
        y: { type: 'linear', ...axisBounds(spec, 'y', ys), title: axisTitle(optionalString(spec, 'y_label')) },
      },
      interaction: { mode: 'nearest', axis: 'x', intersect: false },
      plugins: { legend: { labels: { filter: (item, data) => !data.datasets[item.datasetIndex].rio10PerBin } } },
    },
  };
}

function binnedConfig(spec) {
  if (spec.bins === undefined && Array.isArray(spec.series)) return binnedSeriesConfig(spec);
  const bins = binList(spec);
  const window = optionalNumber(spec, 'window') ?? 10;
  if (!Number.isInteger(window) || window < 1) throw new ChartSpecError('"window" must be a positive integer');
  const average = frameWeightedAverage(bins, window);
  const centre = (b) => (b.lo + b.hi) / 2;
  const points = bins.filter((b) => b.frames > 0 && b.value !== null).map((b) => ({ x: centre(b), y: b.value }));
  const line = bins.map((b, i) => ({ x: centre(b), y: average[i] }));
  const filled = bins.filter((b) => b.frames > 0);
  const x = {
    min: optionalNumber(spec, 'x_min') ?? (filled.length > 0 ? Math.min(...filled.map((b) => b.lo)) : undefined),
    max: optionalNumber(spec, 'x_max') ?? (filled.length > 0 ? Math.max(...filled.map((b) => b.hi)) : undefined),
  };
  // Trim the line to the drawn x range so it does not run along the axis outside it.
  const shown = line.filter((p) => (x.min === undefined || p.x >= x.min) && (x.max === undefined || p.x <= x.max));
  const datasets = [
    {
      label: optionalString(spec, 'point_name') || 'per bin',
      data: points,
      parsing: false,
      showLine: false,
      borderColor: PALETTE[0],
      backgroundColor: PALETTE[0],
      pointRadius: 3,
      pointHoverRadius: 5,
      clip: false,  // points at y = 1 are drawn whole
    },
    {
      label: optionalString(spec, 'average_name') || `average over the frames of ${window} bins`,
      data: shown,
      parsing: false,
      borderColor: PALETTE[1],
      backgroundColor: PALETTE[1],
      borderWidth: 2,
      borderDash: [6, 4],
      pointStyle: 'line',
      pointRadius: 0,
      pointHoverRadius: 3,
      spanGaps: false,
    },
  ];
  const ys = [...points.map((p) => p.y), ...shown.map((p) => p.y)];
  return {
    type: 'line',
    data: { datasets },
    options: {
      scales: {
        // The bounds are the data's, not round numbers: no tick label at them.
        x: { type: 'linear', ...x, ticks: { includeBounds: false }, title: axisTitle(optionalString(spec, 'x_label')) },
        y: { type: 'linear', ...axisBounds(spec, 'y', ys), title: axisTitle(optionalString(spec, 'y_label')) },
      },
      interaction: { mode: 'nearest', axis: 'x', intersect: false },
      plugins: { legend: { labels: { usePointStyle: true, boxWidth: 16, boxHeight: 6 } } },
    },
  };
}

// Builds the Chart.js configuration of a chart spec; throws ChartSpecError naming the problem.
export function chartConfig(spec) {
  if (spec === null || typeof spec !== 'object') throw new ChartSpecError('a chart must be an object');
  let config;
  if (spec.kind === 'line') config = lineConfig(spec);
  else if (spec.kind === 'bar') config = barConfig(spec);
  else if (spec.kind === 'binned') config = binnedConfig(spec);
  else throw new ChartSpecError(`unknown chart kind ${JSON.stringify(spec.kind)} (line, bar or binned)`);
  const title = optionalString(spec, 'title');
  Object.assign(config.options, {
    animation: false,
    maintainAspectRatio: false,
  });
  Object.assign(config.options.plugins ?? (config.options.plugins = {}), {
    title: { display: title !== '', text: title, font: { size: 15, weight: 'bold' } },
    legend: { display: config.data.datasets.length > 0, position: 'top', ...config.options.plugins?.legend },
    tooltip: { enabled: true },
  });
  return config;
}

// Draws `spec` into a <canvas> (kept at its own size) or into a container element (a new
// responsive canvas inside a div.rio10-chart, whose height comes from CSS or spec.height_px).
// Returns the Chart instance; call .destroy() on it before drawing into the same canvas again.
export function renderChart(canvasOrContainer, spec) {
  const config = chartConfig(spec);
  let canvas = canvasOrContainer;
  if (!(canvasOrContainer instanceof HTMLCanvasElement)) {
    const box = document.createElement('div');
    box.className = 'rio10-chart';
    if (isFiniteNumber(spec.height_px) && spec.height_px > 0) box.style.height = `${spec.height_px}px`;
    canvas = document.createElement('canvas');
    canvas.setAttribute('role', 'img');
    canvas.setAttribute('aria-label', optionalString(spec, 'title') || 'chart');
    box.appendChild(canvas);
    canvasOrContainer.appendChild(box);
  } else {
    config.options.responsive = false;
  }
  // What was drawn, for tests and print scripts: each dataset's label and point count.
  canvas.dataset.rio10Series = JSON.stringify(
    config.data.datasets.map((d) => ({
      label: d.label,
      points: d.data.filter((v) => v !== null && (typeof v === 'number' || isFiniteNumber(v.y))).length,
    })),
  );
  return new Chart(canvas, config);
}
