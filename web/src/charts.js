// The shared chart code of report.html and the leaderboard pages: one chart spec (the "chart"
// object of a report document, docs/FORMATS.md "Report documents") drawn with Chart.js on a
// canvas. No animation, so a chart is fully drawn when renderChart returns.
//
//   line: {kind: "line", title?, x_label?, y_label?, x_min?, x_max?, y_min?, y_max?,
//          series: [{name, x: [numbers], y: [numbers or null], color?}]}
//   bar:  {kind: "bar", title?, x_label?, y_label?, y_min?, y_max?, categories: [strings],
//          series: [{name, values: [numbers or null], color?}]}
// Without y_min/y_max, a y axis whose values all lie in [0, 1] is drawn as 0..1 (fractions);
// an x axis without bounds fits the data.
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
    return {
      label: s.name,
      data: s.values.map(numberOrNull),
      backgroundColor: s.color,
      borderColor: s.color,
      borderWidth: 1,
    };
  });
  const values = datasets.flatMap((d) => d.data);
  const bounds = axisBounds(spec, 'y', values);
  return {
    type: 'bar',
    data: { labels, datasets },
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

// Builds the Chart.js configuration of a chart spec; throws ChartSpecError naming the problem.
export function chartConfig(spec) {
  if (spec === null || typeof spec !== 'object') throw new ChartSpecError('a chart must be an object');
  let config;
  if (spec.kind === 'line') config = lineConfig(spec);
  else if (spec.kind === 'bar') config = barConfig(spec);
  else throw new ChartSpecError(`unknown chart kind ${JSON.stringify(spec.kind)} (line or bar)`);
  const title = optionalString(spec, 'title');
  Object.assign(config.options, {
    animation: false,
    maintainAspectRatio: false,
  });
  Object.assign(config.options.plugins ?? (config.options.plugins = {}), {
    title: { display: title !== '', text: title, font: { size: 15, weight: 'bold' } },
    legend: { display: config.data.datasets.length > 0, position: 'top' },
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
  return new Chart(canvas, config);
}
