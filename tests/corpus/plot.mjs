// The ratios of bundle bytes to Draco's bytes, per mesh, as an SVG: meshes sorted by the
// ratio at the full stream's PSNR, log scale, the targets' lines at 0.5 and 1.05,
// Draco's own bytes at 1, and the rank of 80 % of the meshes. A ratio known only as a bound is a triangle pointing where the
// true ratio lies.

const series = [
  { key: 'full', label: "at the full stream's PSNR", color: '#1f4fa8', r: 4 },
  { key: 70, label: 'at 70 dB', color: '#d2691e', r: 3.2 },
  { key: 60, label: 'at 60 dB', color: '#2e9d3a', r: 2.6 },
];
const guides = [
  { at: 0.5, label: '0.5 (70 dB target)', dash: '5,3', color: '#d2691e' },
  { at: 1, label: '1 (as many bytes as Draco)', dash: '', color: '#444' },
  { at: 1.05, label: '1.05 (full-stream target)', dash: '2,2', color: '#1f4fa8' },
];

function marker(xText, yText, s, bound) {
  const x = Number(xText), y = Number(yText), d = s.r + 1;
  if (bound === '>=') return `<path d="M${x},${y - d} L${x + d},${y + d} L${x - d},${y + d} Z" fill="none" stroke="${s.color}" stroke-width="1.4"/>`;
  if (bound === '<=') return `<path d="M${x},${y + d} L${x + d},${y - d} L${x - d},${y - d} Z" fill="none" stroke="${s.color}" stroke-width="1.4"/>`;
  return `<circle cx="${x}" cy="${y}" r="${s.r}" fill="${s.color}" fill-opacity="0.85"/>`;
}

// rows: analyseMesh results. Returns the SVG text.
export function ratioSvg(rows, title) {
  const shown = rows.filter((a) => a.ratio?.full).sort((a, b) => a.ratio.full.value - b.ratio.full.value);
  const all = shown.flatMap((a) => series.map((s) => a.ratio[s.key]?.value).filter((v) => v > 0));
  const lo = Math.log10(Math.min(0.2, ...all)) - 0.06, hi = Math.log10(Math.max(5, ...all)) + 0.08;
  const L = 62, R = 24, T = 76, plotH = 380, B = 150, step = 15;
  const W = Math.max(820, L + R + step * (shown.length + 1)), H = T + plotH + B;
  const X = (i) => (L + step * (i + 1)).toFixed(1);
  const Y = (v) => (T + ((hi - Math.log10(v)) / (hi - lo)) * plotH).toFixed(1);
  let s = `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="11">\n`;
  s += `<rect width="${W}" height="${H}" fill="white"/>\n<text x="${L}" y="18" font-size="13">${title}</text>\n`;
  for (let e = Math.floor(lo); e <= Math.ceil(hi); ++e) {
    for (const m of [1, 2, 5]) {
      const v = m * 10 ** e;
      if (Math.log10(v) < lo || Math.log10(v) > hi) continue;
      s += `<line x1="${L}" x2="${W - R}" y1="${Y(v)}" y2="${Y(v)}" stroke="#e4e4e4"/>`;
      s += `<text x="${L - 6}" y="${Number(Y(v)) + 4}" text-anchor="end">${v >= 1 ? v : v.toPrecision(1)}</text>\n`;
    }
  }
  for (const g of guides) {
    s += `<line x1="${L}" x2="${W - R}" y1="${Y(g.at)}" y2="${Y(g.at)}" stroke="${g.color}" stroke-width="1.3"${g.dash ? ` stroke-dasharray="${g.dash}"` : ''}/>`;
    s += `<text x="${W - R - 4}" y="${Number(Y(g.at)) + (g.at === 1.05 ? -4 : 12)}" text-anchor="end" fill="${g.color}">${g.label}</text>\n`;
  }
  // The targets ask for 80 % of the meshes: the ratio of the mesh at that rank.
  const at80 = Number(X(Math.ceil(0.8 * shown.length) - 1)) + step / 2;
  s += `<line x1="${at80}" x2="${at80}" y1="${T}" y2="${T + plotH}" stroke="#888" stroke-dasharray="3,3"/>`;
  s += `<text x="${at80 - 4}" y="${T + 12}" text-anchor="end" fill="#666">← 80 % of the meshes</text>\n`;
  s += `<rect x="${L}" y="${T}" width="${W - L - R}" height="${plotH}" fill="none" stroke="#444"/>\n`;
  s += `<text x="16" y="${T + plotH / 2}" transform="rotate(-90 16 ${T + plotH / 2})" text-anchor="middle">bundle bytes / Draco bytes (log scale)</text>\n`;
  shown.forEach((a, i) => {
    s += `<line x1="${X(i)}" x2="${X(i)}" y1="${T}" y2="${T + plotH}" stroke="#f2f2f2"/>`;
    for (const se of series) {
      const r = a.ratio[se.key];
      if (r && r.value > 0) s += marker(X(i), Y(r.value), se, r.bound);
    }
    s += `<text x="${X(i)}" y="${T + plotH + 8}" transform="rotate(60 ${X(i)} ${T + plotH + 8})" font-size="10">${a.name}</text>\n`;
  });
  series.forEach((se, k) => {
    const x = L + 10 + 190 * k;
    s += `${marker(x, 42, se, '=')}<text x="${x + 9}" y="46" fill="${se.color}">${se.label}</text>`;
  });
  s += `\n${marker(L + 10, 62, series[0], '>=')}${marker(L + 24, 62, series[0], '<=')}`;
  s += `<text x="${L + 33}" y="66" fill="#555">a bound: the ratio is at least / at most this (Draco's curve, qp 6..16 and on to 30 at most, does not reach that PSNR)</text>\n`;
  return `${s}</svg>\n`;
}
